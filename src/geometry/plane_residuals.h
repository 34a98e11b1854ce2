// Plane residuals (FORMAT.md 6.8, coding bit 4): a parallelogram's miss lies mostly in the
// surface's tangent plane. The local normal n, from the decoded faces around the vertex, names
// the axis k nearest to it; the residual's other two coordinates are coded first and k's is
// predicted from the plane n . e = 0. On a smooth scan the miss across the surface is a few
// units where the miss along it is tens (nefertiti at 14 bits: 6 against 21).
// Integers only (modes 1 and 3): every step is exact integer arithmetic, so both sides agree.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>


namespace quadzip::geom {

// The coordinates' order (the two off-normal axes ascending, then k) and the reduced normal.
struct PlaneFrame {
  int order[3] = {0, 1, 2};
  int64_t n[3] = {0, 0, 0};  // |n| < 2^15; n[order[2]] != 0 when on
  bool on = false;
};

namespace plane_detail {
inline uint64_t magnitude(int64_t x) { return x < 0 ? 0 - uint64_t(x) : uint64_t(x); }
// a / b rounded half away from zero, b != 0.
inline int64_t rounded_quotient(int64_t a, int64_t b) {
  const uint64_t ua = magnitude(a), ub = magnitude(b);
  const int64_t q = int64_t((ua + ub / 2) / ub);
  return (a < 0) != (b < 0) ? -q : q;
}
}  // namespace plane_detail

// The triangles the predictor's terms span (predict.h): each quad term's (n1, o, n2), each
// triangle candidate's neighbour (b, a, o), in the predictor's order, the first kMaxTriangles.
struct PlaneTriangles {
  static constexpr int kMaxTriangles = 8;
  uint32_t tri[kMaxTriangles][3];
  int count = 0;
  void add(uint32_t a, uint32_t b, uint32_t c) {
    if (count == kMaxTriangles) return;
    tri[count][0] = a, tri[count][1] = b, tri[count][2] = c;
    ++count;
  }
};

// n is the sum of the triangles' cross products (b - a) x (c - a), the differences first
// shifted right by one common amount so that none exceeds 20 bits, then n shifted so that none
// of its coordinates exceeds 15 bits.
template <class V>
PlaneFrame plane_frame(const PlaneTriangles& triangles, const V& v) {
  const int count = triangles.count;
  const auto& tri = triangles.tri;
  PlaneFrame f;
  if (!count) return f;
  int64_t d[PlaneTriangles::kMaxTriangles][2][3];
  uint64_t widest = 0;
  for (int i = 0; i < count; ++i)
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < 3; ++k) {
        d[i][s][k] = int64_t(v[3 * size_t{tri[i][s + 1]} + k]) - int64_t(v[3 * size_t{tri[i][0]} + k]);
        widest |= plane_detail::magnitude(d[i][s][k]);
      }
  const int shift = std::max(0, int(std::bit_width(widest)) - 20);
  int64_t n[3] = {0, 0, 0};
  for (int i = 0; i < count; ++i) {
    int64_t u[3], w[3];
    for (int k = 0; k < 3; ++k) u[k] = d[i][0][k] >> shift, w[k] = d[i][1][k] >> shift;
    n[0] += u[1] * w[2] - u[2] * w[1];
    n[1] += u[2] * w[0] - u[0] * w[2];
    n[2] += u[0] * w[1] - u[1] * w[0];
  }
  const uint64_t top = plane_detail::magnitude(n[0]) | plane_detail::magnitude(n[1]) | plane_detail::magnitude(n[2]);
  const int down = std::max(0, int(std::bit_width(top)) - 15);
  int k = 0;
  for (int a = 0; a < 3; ++a) {
    f.n[a] = n[a] >> down;
    if (plane_detail::magnitude(f.n[a]) > plane_detail::magnitude(f.n[k])) k = a;
  }
  if (f.n[k] == 0) return f;
  f.on = true;
  f.order[0] = k == 0 ? 1 : 0;
  f.order[1] = k == 2 ? 1 : 2;
  f.order[2] = k;
  return f;
}

// The prediction of coordinate order[2]'s residual from the other two: -(n_i e_i + n_j e_j) / n_k,
// 0 when either is 2^40 or more (no overflow: |n| < 2^15).
inline int64_t plane_prediction(const PlaneFrame& f, int64_t ei, int64_t ej) {
  constexpr uint64_t kLimit = uint64_t{1} << 40;
  if (!f.on || plane_detail::magnitude(ei) >= kLimit || plane_detail::magnitude(ej) >= kLimit) return 0;
  return plane_detail::rounded_quotient(-(f.n[f.order[0]] * ei + f.n[f.order[1]] * ej), f.n[f.order[2]]);
}

// e (x, y, z) -> the coded triple, and back.
inline void to_plane(const PlaneFrame& f, const int64_t e[3], int64_t out[3]) {
  out[0] = e[f.order[0]];
  out[1] = e[f.order[1]];
  out[2] = e[f.order[2]] - plane_prediction(f, out[0], out[1]);
}
inline void from_plane(const PlaneFrame& f, const int64_t coded[3], int64_t e[3]) {
  e[f.order[0]] = coded[0];
  e[f.order[1]] = coded[1];
  e[f.order[2]] = coded[2] + plane_prediction(f, coded[0], coded[1]);
}

}  // namespace quadzip::geom
