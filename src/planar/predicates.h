// Exact integer predicates of the 2D Delaunay coder (design/delaunay2d.md sections 2 and 6).
//
// Coordinates are integers below 2^kCoordBits (plus the construction's bounding box one unit
// outside), so orient() fits int64 and incircle() fits __int128 without any rounding: both
// sides of the codec see exactly the same signs, including every co-circular tie.
#pragma once

#include <cstdint>

namespace quadzip::planar {

inline constexpr int kCoordBits = 28;  // 4 * (28 + 2) + 8 bits < 127: incircle fits __int128

struct Point {
  int64_t x = 0, y = 0;
  friend bool operator==(const Point&, const Point&) = default;
};

__extension__ using int128 = __int128;  // GCC and Clang; exact predicates need 120 bits

// > 0 iff a, b, c turn counter-clockwise.
inline int64_t orient(const Point& a, const Point& b, const Point& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// > 0 iff d lies strictly inside the circle through the counter-clockwise triangle a, b, c.
inline int sign_incircle(const Point& a, const Point& b, const Point& c, const Point& d) {
  const int128 adx = a.x - d.x, ady = a.y - d.y;
  const int128 bdx = b.x - d.x, bdy = b.y - d.y;
  const int128 cdx = c.x - d.x, cdy = c.y - d.y;
  const int128 alift = adx * adx + ady * ady;
  const int128 blift = bdx * bdx + bdy * bdy;
  const int128 clift = cdx * cdx + cdy * cdy;
  const int128 det = alift * (bdx * cdy - bdy * cdx) + blift * (cdx * ady - cdy * adx) +
                     clift * (adx * bdy - ady * bdx);
  return det > 0 ? 1 : det < 0 ? -1 : 0;
}

// The tie-break priority: lexicographic (x, y), larger wins (CGAL's perturbation order).
inline bool higher_priority(const Point& p, const Point& q) {
  return p.x != q.x ? p.x > q.x : p.y > q.y;
}

// Edge ab with counter-clockwise triangles (a, b, c) and (b, a, d) is illegal iff d is inside
// the circle of abc, or on it and the highest-priority of the four points is a or b. This is a
// symbolic perturbation of the lifting, so the constrained Delaunay triangulation it defines is
// unique and Lawson's flips always reach it.
inline bool illegal(const Point& a, const Point& b, const Point& c, const Point& d) {
  const int s = sign_incircle(a, b, c, d);
  if (s != 0) return s > 0;
  const Point& ab = higher_priority(a, b) ? a : b;
  const Point& cd = higher_priority(c, d) ? c : d;
  return higher_priority(ab, cd);
}

// A flip of ab into cd needs the quad a, d, b, c strictly convex.
inline bool flippable(const Point& a, const Point& b, const Point& c, const Point& d) {
  return orient(a, d, c) > 0 && orient(d, b, c) > 0;
}

// Context bucket of a legal edge: S = cot(angle at c) + cot(angle at d) >= 0 (0 iff the four
// points are co-circular) in 8 buckets: 0, then S below 1/16, 1/8, 1/4, 1/2, 1, 2, else.
inline int cotangent_bucket(const Point& a, const Point& b, const Point& c, const Point& d) {
  const int128 dot_c = int128(a.x - c.x) * (b.x - c.x) + int128(a.y - c.y) * (b.y - c.y);
  const int128 cross_c = int128(a.x - c.x) * (b.y - c.y) - int128(a.y - c.y) * (b.x - c.x);
  const int128 dot_d = int128(b.x - d.x) * (a.x - d.x) + int128(b.y - d.y) * (a.y - d.y);
  const int128 cross_d = int128(b.x - d.x) * (a.y - d.y) - int128(b.y - d.y) * (a.x - d.x);
  const int128 num = dot_c * cross_d + dot_d * cross_c;
  const int128 den = cross_c * cross_d;  // > 0 for two counter-clockwise triangles
  if (num <= 0) return 0;
  // S < p/q with (p, q) = (1,16), (1,8), (1,4), (1,2), (1,1), (2,1).
  static constexpr int kP[6] = {1, 1, 1, 1, 1, 2}, kQ[6] = {16, 8, 4, 2, 1, 1};
  for (int i = 0; i < 6; ++i)
    if (num * kQ[i] < den * kP[i]) return 1 + i;
  return 7;
}

}  // namespace quadzip::planar
