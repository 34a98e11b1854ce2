// Construction: incremental Delaunay insertion in Hilbert order inside a bounding box (exact
// predicates, visibility walk, Lawson legalisation), Sloan's flip-based recovery of every loop
// edge, a flood fill from the left of each loop edge, then the canonical Lawson pass with the
// tie-break on the domain alone. The box is finite and tight; that is harmless because only
// the flooded domain is kept and the canonical pass makes the result unique.
#include "planar/cdt.h"

#include <algorithm>
#include <bit>
#include <deque>
#include <numeric>
#include <optional>

#include "core/status.h"

namespace quadzip::planar {

namespace {

uint64_t hilbert_index(uint32_t x, uint32_t y) {
  constexpr uint32_t n = 1u << 16;
  uint64_t d = 0;
  for (uint32_t s = n / 2; s > 0; s /= 2) {
    const uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
    d += uint64_t{s} * s * ((3 * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) x = n - 1 - x, y = n - 1 - y;
      std::swap(x, y);
    }
  }
  return d;
}

std::string edge_name(uint32_t a, uint32_t b) { return std::to_string(a) + "-" + std::to_string(b); }

class Builder {
 public:
  Builder(std::span<const Point> points, uint64_t limit) : m_(uint32_t(points.size())), limit_(limit) {
    p_.assign(points.begin(), points.end());
  }

  Result<TriTable> run(std::span<const uint32_t> loops) {
    if (auto s = check_duplicates()) return *s;
    make_box();
    std::vector<uint32_t> all(m_);
    std::iota(all.begin(), all.end(), 0u);
    uint32_t hint = 0;
    for (uint32_t i : hilbert_order(p_, all))
      if (auto s = insert(i, hint)) return *s;
    t_.fixed.assign(t_.v.size(), 0);
    uint32_t s = 0;
    for (uint32_t k : loops) {
      for (uint32_t j = 0; j < k; ++j)
        if (auto e = recover(s + j, s + (j + 1) % k)) return *e;
      s += k;
    }
    return extract(loops);
  }

 private:
  std::optional<Status> fail(std::string what) const { return make_error(Error::kCorrupt, std::move(what)); }
  bool spend(uint64_t n = 1) { return (work_ += n) <= limit_; }
  std::optional<Status> over_limit() const {
    return fail("triangulation needs more work than the format allows (pathological input)");
  }

  std::optional<Status> check_duplicates() {
    std::vector<uint32_t> idx(m_);
    std::iota(idx.begin(), idx.end(), 0u);
    std::sort(idx.begin(), idx.end(), [&](uint32_t a, uint32_t b) {
      return p_[a].x != p_[b].x ? p_[a].x < p_[b].x : p_[a].y != p_[b].y ? p_[a].y < p_[b].y : a < b;
    });
    for (size_t i = 1; i < idx.size(); ++i)
      if (p_[idx[i]] == p_[idx[i - 1]])
        return fail("duplicate (x,y) point: vertices " + std::to_string(idx[i - 1]) + " and " +
                    std::to_string(idx[i]));
    return std::nullopt;
  }

  uint32_t add_triangle(uint32_t a, uint32_t b, uint32_t c) {
    const uint32_t first = uint32_t(t_.v.size());
    t_.v.insert(t_.v.end(), {a, b, c});
    t_.o.insert(t_.o.end(), {kNoCorner, kNoCorner, kNoCorner});
    return first;
  }

  void make_box() {
    int64_t hi = 0;
    for (const Point& q : p_) hi = std::max({hi, q.x, q.y});
    const int64_t lo = -1, top = hi + 1;
    p_.push_back({lo, lo}), p_.push_back({top, lo}), p_.push_back({top, top}), p_.push_back({lo, top});
    t_.v.reserve(6ull * m_ + 12), t_.o.reserve(6ull * m_ + 12);
    t_.corner_of.assign(m_ + 4, kNoCorner);
    const uint32_t b0 = m_, b1 = m_ + 1, b2 = m_ + 2, b3 = m_ + 3;
    const uint32_t t0 = add_triangle(b0, b1, b2), t1 = add_triangle(b0, b2, b3);
    t_.link(t0 + 1, t1 + 2);  // edge b2-b0
    t_.corner_of[b0] = t0, t_.corner_of[b1] = t0 + 1, t_.corner_of[b2] = t0 + 2, t_.corner_of[b3] = t1 + 2;
  }

  std::optional<Status> insert(uint32_t i, uint32_t& hint) {
    const Point& q = p_[i];
    uint32_t tri = hint, rot = 0, on_edge = kNoCorner;
    for (;;) {  // visibility walk: terminates on a Delaunay triangulation
      if (!spend()) return over_limit();
      bool moved = false;
      int zeros = 0;
      on_edge = kNoCorner;
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t c = 3 * tri + (k + rot) % 3;
        const int64_t s = orient(p_[t_.v[next_corner(c)]], p_[t_.v[prev_corner(c)]], q);
        if (s < 0) {
          if (t_.o[c] == kNoCorner) return fail("point outside the construction box");
          tri = t_.o[c] / 3;
          moved = true;
          break;
        }
        if (s == 0) ++zeros, on_edge = c;
      }
      rot = rot == 2 ? 0 : rot + 1;
      if (moved) continue;
      if (zeros > 1) return fail("duplicate point " + std::to_string(i));
      break;
    }
    std::vector<uint32_t>& stack = stack_;
    stack.clear();
    if (on_edge == kNoCorner) {
      split_triangle(tri, i, stack);
    } else {
      split_edge(on_edge, i, stack);
    }
    while (!stack.empty()) {  // Lawson legalisation of the edges facing the new point
      const uint32_t c = stack.back();
      stack.pop_back();
      const uint32_t d = t_.o[c];
      if (d == kNoCorner) continue;
      const uint32_t a = t_.v[next_corner(c)], b = t_.v[prev_corner(c)], dv = t_.v[d];
      if (sign_incircle(p_[a], p_[b], p_[i], p_[dv]) <= 0) continue;
      if (!flippable(p_[a], p_[b], p_[i], p_[dv])) continue;  // cannot happen with exact predicates
      if (!spend()) return over_limit();
      t_.flip(c);
      stack.push_back(c);
      stack.push_back(prev_corner(d));
    }
    hint = t_.corner_of[i] / 3;
    return std::nullopt;
  }

  // Triangle (a, b, c) with q inside becomes (a, b, q), (b, c, q), (c, a, q).
  void split_triangle(uint32_t tri, uint32_t q, std::vector<uint32_t>& stack) {
    const uint32_t c0 = 3 * tri;
    const uint32_t a = t_.v[c0], b = t_.v[c0 + 1], c = t_.v[c0 + 2];
    const uint32_t across_a = t_.o[c0], across_b = t_.o[c0 + 1];
    const uint32_t t1 = add_triangle(b, c, q), t2 = add_triangle(c, a, q);
    t_.v[c0 + 2] = q;
    t_.link(c0, t1 + 1);
    t_.link(c0 + 1, t2);
    t_.link(t1, t2 + 1);
    t_.link(t1 + 2, across_a);
    t_.link(t2 + 2, across_b);
    t_.corner_of[a] = c0, t_.corner_of[b] = t1, t_.corner_of[c] = t2, t_.corner_of[q] = c0 + 2;
    stack.insert(stack.end(), {c0 + 2, t1 + 2, t2 + 2});
  }

  // q on the edge facing corner x: triangles (v0, v1, v2) and (v3, v2, v1) become (v0, v1, q),
  // (v3, v2, q), (v0, q, v2) and (v3, q, v1).
  void split_edge(uint32_t x, uint32_t q, std::vector<uint32_t>& stack) {
    const uint32_t xn = next_corner(x), xp = prev_corner(x);
    const uint32_t y = t_.o[x], yn = next_corner(y), yp = prev_corner(y);
    const uint32_t v0 = t_.v[x], v1 = t_.v[xn], v2 = t_.v[xp], v3 = t_.v[y];
    const uint32_t across_v1 = t_.o[xn], across_v2 = t_.o[yn];  // edges (v2, v0) and (v1, v3)
    const uint32_t s = add_triangle(v0, q, v2), r = add_triangle(v3, q, v1);
    t_.v[xp] = q;
    t_.v[yp] = q;
    t_.link(x, r);
    t_.link(xn, s + 2);
    t_.link(y, s);
    t_.link(yn, r + 2);
    t_.link(s + 1, across_v1);
    t_.link(r + 1, across_v2);
    t_.corner_of[v0] = x, t_.corner_of[v1] = xn, t_.corner_of[v2] = yn, t_.corner_of[v3] = y;
    t_.corner_of[q] = xp;
    stack.insert(stack.end(), {xp, yp, s + 1, r + 1});
  }

  // Makes a-b an edge of the triangulation and marks it fixed (Sloan 1993).
  std::optional<Status> recover(uint32_t a, uint32_t b) {
    uint32_t e = t_.edge_corner(a, b);
    if (e == kNoCorner) {
      std::deque<std::pair<uint32_t, uint32_t>> crossing;
      if (auto s = crossing_edges(a, b, crossing)) return *s;
      const Point& pa = p_[a];
      const Point& pb = p_[b];
      const auto side = [&](uint32_t x) {
        const int64_t s = orient(pa, pb, p_[x]);
        return s > 0 ? 1 : s < 0 ? -1 : 0;
      };
      while (!crossing.empty()) {
        if (!spend()) return over_limit();
        auto [u, w] = crossing.front();
        crossing.pop_front();
        const uint32_t c = t_.edge_corner(u, w);
        if (c == kNoCorner || t_.o[c] == kNoCorner) return fail("constraint recovery lost an edge");
        const uint32_t v0 = t_.v[c], v1 = t_.v[next_corner(c)], v2 = t_.v[prev_corner(c)];
        const uint32_t v3 = t_.v[t_.o[c]];
        if (!flippable(p_[v1], p_[v2], p_[v0], p_[v3])) {
          crossing.emplace_back(u, w);
          continue;
        }
        t_.flip(c);
        if (side(v0) * side(v3) < 0) crossing.emplace_back(v0, v3);
      }
      e = t_.edge_corner(a, b);
      if (e == kNoCorner) return fail("loop edge " + edge_name(a, b) + " could not be recovered");
    }
    t_.fixed[e] = 1;
    if (t_.o[e] != kNoCorner) t_.fixed[t_.o[e]] = 1;
    return std::nullopt;
  }

  // The edges crossed by segment a-b, in order from a; rejects a vertex on the segment and a
  // crossed constraint.
  std::optional<Status> crossing_edges(uint32_t a, uint32_t b,
                                       std::deque<std::pair<uint32_t, uint32_t>>& out) {
    const Point& pa = p_[a];
    const Point& pb = p_[b];
    const auto on_segment = [&](uint32_t x) {
      const Point& px = p_[x];
      return orient(pa, pb, px) == 0 && (px.x - pa.x) * (pb.x - pa.x) + (px.y - pa.y) * (pb.y - pa.y) > 0;
    };
    const uint32_t start = t_.corner_of[a];
    uint32_t k = start, found = kNoCorner;
    for (size_t guard = 0; guard < t_.v.size(); ++guard) {  // the fan of a is closed
      if (!spend()) return *over_limit();
      const uint32_t u = t_.v[next_corner(k)], w = t_.v[prev_corner(k)];
      if (on_segment(u) && u < m_) return fail("vertex " + std::to_string(u) + " lies on loop edge " + edge_name(a, b));
      if (orient(pa, pb, p_[u]) < 0 && orient(pa, pb, p_[w]) > 0) {
        found = k;
        break;
      }
      k = next_corner(t_.o[next_corner(k)]);
      if (k == start) break;
    }
    if (found == kNoCorner) return fail("loop edge " + edge_name(a, b) + " leaves no triangle at its start");
    k = found;
    uint32_t u = t_.v[next_corner(k)], w = t_.v[prev_corner(k)];
    for (;;) {
      if (!spend()) return *over_limit();
      if (t_.fixed[k]) return fail("loop edges " + edge_name(a, b) + " and " + edge_name(u, w) + " cross");
      out.emplace_back(u, w);
      const uint32_t d = t_.o[k];
      if (d == kNoCorner) return fail("loop edge " + edge_name(a, b) + " leaves the construction box");
      const uint32_t x = t_.v[d];
      if (x == b) return std::nullopt;
      const int64_t s = orient(pa, pb, p_[x]);
      if (s == 0) return fail("vertex " + std::to_string(x) + " lies on loop edge " + edge_name(a, b));
      if (s < 0) {
        k = prev_corner(d), u = x;
      } else {
        k = next_corner(d), w = x;
      }
    }
  }

  Result<TriTable> extract(std::span<const uint32_t> loops) {
    const uint32_t nt = t_.triangle_count();
    std::vector<uint8_t> inside(nt, 0);
    std::vector<uint32_t> queue, right;
    uint32_t s = 0;
    for (uint32_t k : loops) {
      for (uint32_t j = 0; j < k; ++j) {
        const uint32_t a = s + j, b = s + (j + 1) % k;
        const uint32_t e = t_.edge_corner(a, b);
        if (e == kNoCorner) return *fail("loop edge " + edge_name(a, b) + " missing");
        const bool forward = t_.v[next_corner(e)] == a;  // e's triangle runs a -> b
        const uint32_t other = t_.o[e];
        const uint32_t left = forward ? e / 3 : other / 3;
        if (!forward && other == kNoCorner) return *fail("loop edge " + edge_name(a, b) + " has no triangle on its left");
        if (!inside[left]) inside[left] = 1, queue.push_back(left);
        right.push_back(forward ? (other == kNoCorner ? kNoCorner : other / 3) : e / 3);
      }
      s += k;
    }
    while (!queue.empty()) {
      const uint32_t tri = queue.back();
      queue.pop_back();
      if (!spend()) return *over_limit();
      for (uint32_t c = 3 * tri; c < 3 * tri + 3; ++c) {
        if (t_.v[c] >= m_)
          return *fail("the domain leaks past the outer loops (an outer loop stored clockwise)");
        if (t_.fixed[c] || t_.o[c] == kNoCorner) continue;
        const uint32_t n = t_.o[c] / 3;
        if (!inside[n]) inside[n] = 1, queue.push_back(n);
      }
    }
    s = 0;
    size_t edge = 0;
    for (uint32_t k : loops) {
      for (uint32_t j = 0; j < k; ++j, ++edge)
        if (right[edge] != kNoCorner && inside[right[edge]])
          return *fail("loop edge " + edge_name(s + j, s + (j + 1) % k) + " has the domain on both sides");
      s += k;
    }
    // Compact copy of the domain over vertices 0..m-1.
    std::vector<uint32_t> new_id(nt, kNoCorner);
    uint32_t count = 0;
    for (uint32_t tri = 0; tri < nt; ++tri)
      if (inside[tri]) new_id[tri] = count++;
    TriTable d;
    d.v.resize(3ull * count);
    d.o.resize(3ull * count);
    d.corner_of.assign(m_, kNoCorner);
    for (uint32_t tri = 0; tri < nt; ++tri) {
      if (!inside[tri]) continue;
      for (uint32_t j = 0; j < 3; ++j) {
        const uint32_t c = 3 * tri + j, nc = 3 * new_id[tri] + j;
        d.v[nc] = t_.v[c];
        d.corner_of[t_.v[c]] = nc;
        if (t_.fixed[c] || t_.o[c] == kNoCorner) {
          d.o[nc] = kNoCorner;
        } else {
          const uint32_t n = t_.o[c];
          if (!inside[n / 3]) return *fail("domain flood inconsistent");
          d.o[nc] = 3 * new_id[n / 3] + n % 3;
        }
      }
    }
    for (uint32_t i = 0; i < m_; ++i)
      if (d.corner_of[i] == kNoCorner) return *fail("vertex " + std::to_string(i) + " is not inside the domain");
    p_.resize(m_);
    const uint64_t left = limit_ > work_ ? limit_ - work_ : 0;
    if (!lawson(d, p_, left, [](uint32_t, uint32_t, uint32_t, uint32_t) {})) return *over_limit();
    return d;
  }

  uint32_t m_;
  uint64_t limit_, work_ = 0;
  std::vector<Point> p_;
  TriTable t_;
  std::vector<uint32_t> stack_;
};

}  // namespace

std::vector<uint32_t> hilbert_order(std::span<const Point> points, std::span<const uint32_t> subset) {
  int64_t hi = 0;
  for (uint32_t i : subset) hi = std::max({hi, points[i].x, points[i].y});
  const int shift = std::max(0, int(std::bit_width(uint64_t(hi))) - 16);
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  keyed.reserve(subset.size());
  for (uint32_t i : subset)
    keyed.emplace_back(hilbert_index(uint32_t(points[i].x >> shift), uint32_t(points[i].y >> shift)), i);
  std::sort(keyed.begin(), keyed.end(), [&](const auto& l, const auto& r) {
    if (l.first != r.first) return l.first < r.first;
    const Point& a = points[l.second];
    const Point& b = points[r.second];
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : l.second < r.second;
  });
  std::vector<uint32_t> out;
  out.reserve(keyed.size());
  for (auto& [key, i] : keyed) out.push_back(i);
  return out;
}

Result<TriTable> build_cdt(std::span<const Point> points, std::span<const uint32_t> loop_sizes,
                           uint64_t work_limit) {
  for (const Point& q : points)
    if (q.x < 0 || q.y < 0 || q.x >= (int64_t{1} << kCoordBits) || q.y >= (int64_t{1} << kCoordBits))
      return make_error(Error::kCorrupt, "coordinate outside the 28-bit grid");
  Builder b(points, work_limit);
  return b.run(loop_sizes);
}

}  // namespace quadzip::planar
