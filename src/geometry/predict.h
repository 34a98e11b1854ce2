// Position prediction in decoder order (design/geometry.md section 4, predictor "e", extended
// to every face degree): the mean of every quad parallelogram n1 + n2 - o around the vertex
// whose three other corners are decoded; else the parallelogram of its first triangle whose far
// edge borders a decoded triangle; else, in polygons of five or more corners, the regular-polygon
// continuation of three decoded corners in a row; else, for w2/w3 of the introducing quad, the
// across-gate prediction from the face beyond its gate; else the mean of decoded neighbours;
// else the previous vertex. Written once for integer positions (quantized or decimal; symmetric
// rounded division) and for float32 values (computed in double, rounded to float). Must match
// on both sides exactly (FORMAT.md 6.1).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "geometry/plane_residuals.h"
#include "geometry/topology.h"

namespace quadzip::geom {

// Integers: averages with symmetric rounding (geometry.md's rdiv).
struct IntDomain {
  using T = int64_t;
  static T mean(T sum, int64_t n) {
    const uint64_t half = uint64_t(n) / 2;
    return sum >= 0 ? T(divide(uint64_t(sum) + half, n)) : -T(divide(uint64_t(-sum) + half, n));
  }
  // The common counts by constants, which compile to a multiply: a 64-bit division was a fifth
  // of the predictor's time (and n is 1 for most parallelogram predictions).
  static uint64_t divide(uint64_t a, int64_t n) {
    switch (n) {
      case 1: return a;
      case 2: return a / 2;
      case 3: return a / 3;
      case 4: return a / 4;
      case 5: return a / 5;
      case 6: return a / 6;
      default: return a / uint64_t(n);
    }
  }
};

// Floats: the arithmetic is done in double and rounded once to float; a non-finite prediction
// becomes 0 so that NaN payloads never matter.
struct FloatDomain {
  using T = double;
  static T mean(T sum, int64_t n) {
    const float f = static_cast<float>(sum / double(n));
    return std::isfinite(f) ? double(f) : 0.0;
  }
};

#define QZ_LAMBDA_INLINE __attribute__((always_inline))

// How a vertex was predicted (the table residuals take it as context: a mean of more
// parallelograms misses by less): from 1, 2, or 3 or more quad parallelograms, across the gate,
// from its neighbours or the previous vertex, from a triangle with one or with more of r's
// triangles decodable (a vertex introduced late, its ring mostly decoded, misses by more:
// 14 against 10 bits on a scan), or from polygon continuations.
inline constexpr int kPredictionKinds = 8;
enum PredictionKind : uint8_t {
  kOneParallelogram, kTwoParallelograms, kMoreParallelograms, kAcrossGate, kNeighbours,
  kOneTriangle, kMoreTriangles, kPolygon
};

// 2 cos(2 pi / n), the step of a regular n-gon's corner recurrence x' = x + k (x - y) - (y - z),
// by a fixed polynomial in double (libm's cos may differ between platforms; this may not).
// The Taylor series of cos to x^20 (its rest is under 1e-16 for n >= 5), by Horner from the
// highest term: c = 1/20!, then c = 1/(2i)! - x c for i = 9..0, signs alternating.
inline double polygon_turn(uint32_t n) {
  const double th = 6.283185307179586 / double(n), x = th * th;
  double c = 1.0 / 2432902008176640000.0;  // 1 / 20!
  static constexpr double kInverseFactorials[] = {1.0, 1.0 / 2, 1.0 / 24, 1.0 / 720, 1.0 / 40320, 1.0 / 3628800,
                                                  1.0 / 479001600, 1.0 / 87178291200.0, 1.0 / 20922789888000.0,
                                                  1.0 / 6402373705728000.0};  // 1 / (2i)!, i = 0..9
  for (int i = 9; i >= 0; --i) c = kInverseFactorials[i] - x * c;
  return 2.0 * c;
}

// Which of a vertex's k decodable triangle parallelograms (2 <= k <= kMaxTriangleTerms, in face
// order) predict it: a non-zero mask (bit i: term i is in the mean). `mean(mask)` gives a
// mask's prediction (std::array of 3). The coders' choosers (geometry_codec.cpp) pick by the residual's cost and
// code the mask, like Draco's constrained multi-parallelogram; this one, for estimates and
// tests, takes the first.
inline constexpr int kMaxTriangleTerms = 4;
struct FirstTriangle {
  template <class Mean>
  uint32_t operator()(int, Mean&&) const { return 1; }
};

// Positions v are read as v[3 * vertex + axis]: a pointer, or a position_store.h view.
// Returns how the prediction was made. planes (may be null): the triangles of the quad terms,
// or of the triangle candidates, for plane residuals (plane_residuals.h), given before choose
// is asked.
template <class D, class V, class Choose = FirstTriangle>
PredictionKind predict(const Topology& t, const V& v, uint32_t r, typename D::T out[3], Choose&& choose = {},
                       PlaneTriangles* planes = nullptr) {
  using T = typename D::T;
  T sum[3] = {0, 0, 0};
  int64_t n = 0;
  auto add = [&](uint32_t a, uint32_t b, uint32_t o) QZ_LAMBDA_INLINE {  // a + b - o
    for (int k = 0; k < 3; ++k) sum[k] += v[3 * size_t{a} + k] + v[3 * size_t{b} + k] - v[3 * size_t{o} + k];
    ++n;
  };
  auto finish = [&](PredictionKind kind) QZ_LAMBDA_INLINE {
    for (int k = 0; k < 3; ++k) out[k] = D::mean(sum[k], n);
    return kind;
  };
  const auto corners = t.corners_of(r);
  for (uint32_t c : corners) {
    if (t.degree(c) != 4) continue;  // parallelograms live in quads
    const uint32_t n1 = t.at(t.next(c)), o = t.at(t.next(t.next(c))), n2 = t.at(t.prev(c));
    if (n1 < r && n2 < r && o < r) {
      add(n1, n2, o);
      if (planes) planes->add(n1, o, n2);
    }
  }
  if (n) return finish(n == 1 ? kOneParallelogram : n == 2 ? kTwoParallelograms : kMoreParallelograms);
  // Triangles (r, a, b) with a and b decoded whose far edge a -> b borders a triangle (b, a, o)
  // with o decoded: a + b - o each, the first four in face order; with two or more the chooser
  // says which to average. (The mean of all of them missed by more than the first alone on
  // scans, bunny +2 %; the first alone by more than a chosen subset: the later triangles'
  // parallelograms are worse on average but the best of them on many a vertex.)
  T terms[kMaxTriangleTerms][3];
  int nt = 0;
  for (uint32_t c : corners) {
    if (t.degree(c) != 3) continue;
    const uint32_t a = t.at(t.next(c)), b = t.at(t.prev(c));
    uint32_t g;
    if (a >= r || b >= r) continue;
    if (t.has_twins()) {  // the half-edge b -> a twins a -> b, which starts at next(c)
      g = t.twin(t.next(c));
      if (g >= t.face_corners().size()) continue;
    } else if (!t.find_edge(b, a, g)) {
      continue;
    }
    if (t.degree(g) != 3) continue;
    const uint32_t o = t.at(t.prev(g));
    if (o >= r) continue;
    for (int x = 0; x < 3; ++x) terms[nt][x] = v[3 * size_t{a} + x] + v[3 * size_t{b} + x] - v[3 * size_t{o} + x];
    if (planes) planes->add(b, a, o);
    if (++nt == kMaxTriangleTerms) break;
  }
  if (nt) {
    auto mean = [&](uint32_t mask) QZ_LAMBDA_INLINE {
      T s[3] = {0, 0, 0};
      int64_t m = 0;
      for (int i = 0; i < nt; ++i)
        if ((mask >> i) & 1) {
          for (int x = 0; x < 3; ++x) s[x] += terms[i][x];
          ++m;
        }
      return std::array<T, 3>{D::mean(s[0], m), D::mean(s[1], m), D::mean(s[2], m)};
    };
    const std::array<T, 3> p = mean(nt == 1 ? 1u : choose(nt, mean));
    for (int x = 0; x < 3; ++x) out[x] = p[x];
    return nt == 1 ? kOneTriangle : kMoreTriangles;
  }
  // Polygons of 5+ corners: from each run of three decoded corners x1, x2, x3 leading away from
  // r (backward, then forward), the regular polygon's next corner x1 + k (x1 - x2) - (x2 - x3).
  for (uint32_t c : corners) {
    const uint32_t deg = t.degree(c);
    if (deg < 5) continue;
    const double turn = polygon_turn(deg);
    for (int forward = 0; forward < 2; ++forward) {
      auto step = [&](uint32_t x) { return forward ? t.next(x) : t.prev(x); };
      const uint32_t c1 = step(c), c2 = step(c1), x1 = t.at(c1), x2 = t.at(c2), x3 = t.at(step(c2));
      if (x1 >= r || x2 >= r || x3 >= r) continue;
      for (int a = 0; a < 3; ++a) {
        const double p1 = double(v[3 * size_t{x1} + a]), p2 = double(v[3 * size_t{x2} + a]);
        const double term = p1 + turn * (p1 - p2) - (p2 - double(v[3 * size_t{x3} + a]));
        if constexpr (std::is_integral_v<T>) sum[a] += T(std::llround(term));  // half away from 0
        else sum[a] += term;
      }
      ++n;
    }
  }
  if (n) return finish(kPolygon);
  if (!corners.empty()) {
    // Across the gate of the introducing quad F = (w0, w1, w2, w3): the face G beyond w0 -> w1
    // is (w1, w0, g2, g3) with g2 next to w0.
    const uint32_t c = corners[0], base = t.face_begin(t.face(c)), pos = c - base;
    uint32_t gc;
    if (t.degree(c) == 4 && (pos == 2 || pos == 3)) {
      const uint32_t w0 = t.at(base), w1 = t.at(base + 1);
      if (w0 < r && w1 < r && t.gate_corner(r, w1, w0, gc)) {
        // gc sits at w1 in G; G's corners after it: w0, g2, g3 (G may be any polygon).
        const uint32_t after_w0 = t.next(t.next(gc));
        const uint32_t g2 = t.at(after_w0), g3 = t.at(t.next(after_w0));
        const bool quad_g = t.degree(gc) == 4;
        if (pos == 2) {
          if (g2 < r) add(w0, w1, g2);
          if (quad_g && g3 < r) add(w1, w1, g3);
        } else {
          if (quad_g && g3 < r) add(w0, w1, g3);
          if (g2 < r) add(w0, w0, g2);
        }
        if (n) return finish(kAcrossGate);
      }
    }
    for (uint32_t k : corners) {
      for (uint32_t nb : {t.at(t.next(k)), t.at(t.prev(k))}) {
        if (nb >= r) continue;
        for (int a = 0; a < 3; ++a) sum[a] += v[3 * size_t{nb} + a];
        ++n;
      }
    }
    if (n) return finish(kNeighbours);
  }
  for (int k = 0; k < 3; ++k) out[k] = r ? v[3 * size_t{r - 1} + k] : T(0);
  return kNeighbours;
}

}  // namespace quadzip::geom
