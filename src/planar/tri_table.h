// A corner table of triangles for the 2D Delaunay coder: vertex and opposite corner per corner
// (corner c belongs to triangle c / 3), one corner per vertex, and the edge flip that every
// stage (construction, canonical Lawson pass, encoder, replay) is made of.
#pragma once

#include <cstdint>
#include <vector>

#include "core/twins.h"
#include "planar/predicates.h"

namespace quadzip::planar {

inline constexpr uint32_t kNoCorner = 0xffffffffu;

inline uint32_t next_corner(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
inline uint32_t prev_corner(uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }

struct TriTable {
  std::vector<uint32_t> v;            // vertex of each corner
  std::vector<uint32_t> o;            // opposite corner across the edge facing it, or kNoCorner
  std::vector<uint32_t> corner_of;    // one corner of each vertex, or kNoCorner
  std::vector<uint8_t> fixed;         // per corner: the edge facing it is a constraint (may be empty)

  uint32_t triangle_count() const { return uint32_t(v.size() / 3); }

  void link(uint32_t a, uint32_t b) {
    o[a] = b;
    if (b != kNoCorner) o[b] = a;
  }

  // Flips the edge facing corner c (whose triangle is (v0, v1, v2) from c, with (v3, v2, v1)
  // across): afterwards the triangles are (v0, v1, v3) on c's corners and (v3, v2, v0) on the
  // other's, so c faces (v1, v3) and o[c] faces (v2, v0). The caller checks convexity.
  void flip(uint32_t c) {
    const uint32_t c1 = next_corner(c), c2 = prev_corner(c);
    const uint32_t d = o[c], d1 = next_corner(d), d2 = prev_corner(d);
    const uint32_t v0 = v[c], v1 = v[c1], v2 = v[d1], v3 = v[d];
    const uint32_t across_c1 = o[c1], across_d1 = o[d1];
    if (!fixed.empty()) {
      fixed[c] = fixed[d1], fixed[d] = fixed[c1];
      fixed[c1] = fixed[d1] = 0;
    }
    v[c2] = v3;
    v[d2] = v0;
    link(c, across_d1);
    link(d, across_c1);
    link(c1, d1);
    corner_of[v0] = c, corner_of[v1] = c1, corner_of[v2] = d1, corner_of[v3] = d;
  }

  // The corner facing edge {a, b} (either direction), or kNoCorner. O(degree of a).
  uint32_t edge_corner(uint32_t a, uint32_t b) const {
    const uint32_t start = corner_of[a];
    if (start == kNoCorner) return kNoCorner;
    uint32_t k = start;
    for (size_t guard = 0; guard < v.size(); ++guard) {  // around a one way...
      if (v[next_corner(k)] == b) return prev_corner(k);
      if (v[prev_corner(k)] == b) return next_corner(k);
      const uint32_t across = o[next_corner(k)];
      if (across == kNoCorner) break;
      k = next_corner(across);
      if (k == start) return kNoCorner;
    }
    k = start;
    for (size_t guard = 0; guard < v.size(); ++guard) {  // ...then the other way from a border
      const uint32_t across = o[prev_corner(k)];
      if (across == kNoCorner) break;
      k = prev_corner(across);
      if (v[next_corner(k)] == b) return prev_corner(k);
      if (v[prev_corner(k)] == b) return next_corner(k);
    }
    return kNoCorner;
  }

};

// The corner table of CCW triangles (3 vertex ids each) over vertices 0..n-1, opposite corners
// linked by matching directed edges (the caller has checked the soup is manifold).
inline TriTable make_tri_table(const std::vector<uint32_t>& tris, uint32_t n) {
  TriTable t;
  t.v = tris;
  t.corner_of.assign(n, kNoCorner);
  for (uint32_t c = 0; c < tris.size(); ++c) t.corner_of[tris[c]] = c;
  // Corner c faces the edge from its next corner's vertex to its previous one's.
  t.o = core::match_twins(
            uint32_t(tris.size()), [&](uint32_t c) { return tris[next_corner(c)]; },
            [&](uint32_t c) { return tris[prev_corner(c)]; })
            .twin;
  return t;
}

// Canonical Lawson pass: flips illegal edges (predicates.h) until none is left, never across
// a constraint (o == kNoCorner or fixed). Calls on_flip(a, b, c, d) for each flip of ab into
// cd. Returns false if more than max_flips were needed.
template <class OnFlip>
bool lawson(TriTable& t, const std::vector<Point>& p, uint64_t max_flips, OnFlip&& on_flip) {
  std::vector<uint32_t> stack;
  stack.reserve(t.v.size());
  for (uint32_t c = uint32_t(t.v.size()); c-- > 0;)
    if (t.o[c] != kNoCorner && c < t.o[c]) stack.push_back(c);
  uint64_t flips = 0;
  while (!stack.empty()) {
    const uint32_t c = stack.back();
    stack.pop_back();
    const uint32_t d = t.o[c];
    if (d == kNoCorner || (!t.fixed.empty() && t.fixed[c])) continue;
    const uint32_t a = t.v[next_corner(c)], b = t.v[prev_corner(c)], cv = t.v[c], dv = t.v[d];
    if (!illegal(p[a], p[b], p[cv], p[dv])) continue;
    if (!flippable(p[a], p[b], p[cv], p[dv])) continue;  // never on a valid triangulation
    if (++flips > max_flips) return false;
    on_flip(a, b, cv, dv);
    t.flip(c);
    // The four outer edges of the quad may have become illegal.
    stack.push_back(c);
    stack.push_back(d);
    stack.push_back(prev_corner(c));
    stack.push_back(prev_corner(d));
  }
  return true;
}

}  // namespace quadzip::planar
