// Planar triangle meshes for the Delaunay2D tests and benchmark (the kinds of
// design/delaunay2d.md: random Delaunay, random flips, exact and jittered grids, holes,
// non-convex outlines, co-circular sets, terrains), as integer points and CCW triangles, and
// as a scrambled Mesh (shuffled vertices and faces, rotated corners, optionally clockwise).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "planar/cdt.h"
#include "planar/predicates.h"
#include "quadzip/quadzip.h"

namespace quadzip::gen2d {

using planar::Point;
using planar::TriTable;


struct Planar {
  std::vector<Point> pts;
  std::vector<uint32_t> tris;  // CCW
};

// Convex hull, counter-clockwise, collinear border points kept (Andrew's monotone chain).
inline std::vector<uint32_t> hull(const std::vector<Point>& p) {
  std::vector<uint32_t> idx(p.size());
  for (uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](uint32_t a, uint32_t b) { return p[a].x != p[b].x ? p[a].x < p[b].x : p[a].y < p[b].y; });
  std::vector<uint32_t> h;
  for (int pass = 0; pass < 2; ++pass) {
    const size_t base = h.size();
    for (uint32_t i : idx) {
      while (h.size() >= base + 2 && planar::orient(p[h[h.size() - 2]], p[h.back()], p[i]) < 0) h.pop_back();
      h.push_back(i);
    }
    h.pop_back();
    std::reverse(idx.begin(), idx.end());
  }
  return h;
}

// The constrained Delaunay triangulation of points inside their hull, via the codec's own CDT
// (checked for validity and legality by tests/test_delaunay2d.cpp).
inline Planar delaunay(std::vector<Point> pts) {
  const std::vector<uint32_t> h = hull(pts);
  std::vector<uint32_t> order = h;
  std::vector<uint8_t> on(pts.size(), 0);
  for (uint32_t v : h) on[v] = 1;
  for (uint32_t v = 0; v < pts.size(); ++v)
    if (!on[v]) order.push_back(v);
  std::vector<Point> stream;
  for (uint32_t v : order) stream.push_back(pts[v]);
  const uint32_t loops[] = {uint32_t(h.size())};
  auto cdt = planar::build_cdt(stream, loops, planar::cdt_work_limit(stream.size()));
  Planar out;
  out.pts = stream;
  if (cdt.ok()) out.tris = cdt.value().v;  // empty on failure: callers check
  return out;
}

inline std::vector<Point> random_points(std::mt19937& rng, size_t n, int64_t range) {
  std::set<std::pair<int64_t, int64_t>> seen;
  std::vector<Point> pts;
  std::uniform_int_distribution<int64_t> u(0, range - 1);
  while (pts.size() < n) {
    const Point q{u(rng), u(rng)};
    if (seen.insert({q.x, q.y}).second) pts.push_back(q);
  }
  return pts;
}

// Random strictly convex (hence valid) edge flips: the mesh stays a triangulation of the
// same domain but is no longer Delaunay.
inline void random_flips(std::mt19937& rng, Planar& m, size_t count) {
  TriTable t = planar::make_tri_table(m.tris, uint32_t(m.pts.size()));
  for (size_t done = 0, tries = 0; done < count && tries < 50 * count + 100; ++tries) {
    const uint32_t c = uint32_t(rng() % t.v.size());
    if (t.o[c] == planar::kNoCorner) continue;
    const auto& p = m.pts;
    if (!planar::flippable(p[t.v[planar::next_corner(c)]], p[t.v[planar::prev_corner(c)]], p[t.v[c]], p[t.v[t.o[c]]])) continue;
    t.flip(c);
    ++done;
  }
  m.tris = t.v;
}

// A k x k grid of cells of size `cell`, jittered by up to `jitter` (< cell / 4 keeps every cell
// convex), each cell split by a random or fixed diagonal; `keep(i, j)` removes cells (holes,
// non-convex outlines). Unused vertices are dropped.
template <class Keep>
inline Planar grid(std::mt19937& rng, int k, int64_t cell, int64_t jitter, bool random_diagonal, Keep keep) {
  Planar m;
  std::uniform_int_distribution<int64_t> j(-jitter, jitter);
  std::vector<uint32_t> id((k + 1) * (k + 1));
  for (int y = 0; y <= k; ++y)
    for (int x = 0; x <= k; ++x) {
      const bool border = x == 0 || y == 0 || x == k || y == k;
      id[y * (k + 1) + x] = uint32_t(m.pts.size());
      m.pts.push_back({x * cell + (border || !jitter ? 0 : j(rng)), y * cell + (border || !jitter ? 0 : j(rng))});
    }
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      if (!keep(x, y)) continue;
      const uint32_t a = id[y * (k + 1) + x], b = id[y * (k + 1) + x + 1], c = id[(y + 1) * (k + 1) + x + 1],
                     d = id[(y + 1) * (k + 1) + x];
      if (random_diagonal && rng() % 2) {
        m.tris.insert(m.tris.end(), {a, b, d, b, c, d});
      } else {
        m.tris.insert(m.tris.end(), {a, b, c, a, c, d});
      }
    }
  return m;
}

// As a Mesh: positions as floats (exact below 2^24, or scaled to a decimal or binary grid),
// vertices shuffled, faces shuffled and rotated, optionally all clockwise, plus `loose`
// unreferenced vertices.
enum class Coords { kIntegers, kDecimals3, kBinary };
inline Mesh to_mesh(std::mt19937& rng, const Planar& m, bool clockwise, Coords coords, size_t loose = 0,
             const std::vector<float>* z = nullptr) {
  const size_t n = m.pts.size() + loose;
  std::vector<uint32_t> perm(n);
  for (uint32_t i = 0; i < n; ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  Mesh out;
  out.positions.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const Point q = i < m.pts.size() ? m.pts[i] : Point{int64_t(rng() % 1000), int64_t(rng() % 1000)};
    float x = float(q.x), y = float(q.y);
    if (coords == Coords::kDecimals3) x = std::strtof((std::to_string(q.x / 1000) + "." + std::to_string(1000 + q.x % 1000).substr(1)).c_str(), nullptr),
                                      y = std::strtof((std::to_string(q.y / 1000) + "." + std::to_string(1000 + q.y % 1000).substr(1)).c_str(), nullptr);
    if (coords == Coords::kBinary) x = std::ldexp(float(q.x), -12), y = std::ldexp(float(q.y), -12);
    float* p = &out.positions[3 * size_t{perm[i]}];
    p[0] = x, p[1] = y, p[2] = z ? (*z)[i % z->size()] : 0.5f;
  }
  std::vector<uint32_t> faces(m.tris.size() / 3);
  for (uint32_t f = 0; f < faces.size(); ++f) faces[f] = f;
  std::shuffle(faces.begin(), faces.end(), rng);
  for (uint32_t f : faces) {
    uint32_t c[3] = {perm[m.tris[3 * f]], perm[m.tris[3 * f + 1]], perm[m.tris[3 * f + 2]]};
    if (clockwise) std::swap(c[1], c[2]);
    std::rotate(c, c + rng() % 3, c + 3);
    out.add_face(c);
  }
  return out;
}

inline const auto kAll = [](int, int) { return true; };

}  // namespace quadzip::gen2d
