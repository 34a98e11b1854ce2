// Position prediction in decoder order (design/geometry.md section 4, predictor "e"): the mean
// of every quad parallelogram n1 + n2 - o around the vertex whose three other corners are
// decoded; else, for w2/w3 of the introducing quad, the across-gate prediction from the face
// beyond its gate; else the mean of decoded neighbours; else the previous vertex. Written once
// for integer positions (quantized or decimal; symmetric rounded division) and for float32
// values (computed in double, rounded to float). Must match on both sides exactly.
#pragma once

#include <cmath>
#include <cstdint>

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

// How a vertex was predicted (format 8's table residuals take it as context: a mean of more
// parallelograms misses by less): from 1, 2, or 3 or more parallelograms, across the gate, or
// from its neighbours or the previous vertex.
inline constexpr int kPredictionKinds = 5;
enum PredictionKind : uint8_t { kOneParallelogram, kTwoParallelograms, kMoreParallelograms, kAcrossGate, kNeighbours };

// Positions v are read as v[3 * vertex + axis]: a pointer, or a position_store.h view.
// Returns how the prediction was made.
template <class D, class V>
PredictionKind predict(const Topology& t, const V& v, uint32_t r, typename D::T out[3]) {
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
    if (n1 < r && n2 < r && o < r) add(n1, n2, o);
  }
  if (n) return finish(n == 1 ? kOneParallelogram : n == 2 ? kTwoParallelograms : kMoreParallelograms);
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
