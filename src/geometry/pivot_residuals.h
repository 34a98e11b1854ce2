// Pivot residuals of the geometry section (FORMAT.md 6.5).
#pragma once

#include <algorithm>
#include <cstdint>

#include "entropy/class_tree_residuals.h"
#include "entropy/coder_io.h"
#include "geometry/predict.h"

namespace quadzip::geom {
using entropy::kClassContexts;
using entropy::kMaxClass;


// The same classes, contexts and refine bit as the class tree (class_tree_residuals.h), but
// the class is binarised around a pivot, the previous class in the context (uncapped): "same",
// then "up", then the distance beyond one in unary, each step an adaptive bit. Any adaptive
// binarisation models the same distributions; this one takes 2-3 decisions for a typical class
// instead of the tree's 6. Signs and the bits below the refine bit go to the bypass stream
// (Io::raw with a bypass attached), one read per value.
inline constexpr int kPivotSteps = 16;

// The models are kept apart by how the prediction was made (predict.h): quads, the gate and
// neighbour fallbacks together (a quad mesh's streams are as before), one triangle
// parallelogram, and several or a polygon's continuation. A single parallelogram misses by
// more than a mean of several: on triangle scans sharing their models cost 0.3-0.6 %.
inline constexpr int kPivotGroups = 3;
inline int pivot_group(int kind) { return kind < kOneTriangle ? 0 : kind == kOneTriangle ? 1 : 2; }
// shared (coding bit 3, FORMAT.md 6.5): one set of models, [0][0], for every coordinate and
// group. A small mesh's residuals are too few to teach each set apart: sharing takes 2-10 %
// off the geometry of meshes of a few hundred to a few thousand vertices (a quad mesh's
// coordinates often differ enough that it does not pay: the encoder tries both).
struct PivotResidualModels {
  bool shared = false;
  entropy::AdaptiveBit same[kPivotGroups][3][kClassContexts];
  entropy::AdaptiveBit up[kPivotGroups][3][kClassContexts];
  entropy::AdaptiveBit step[kPivotGroups][3][kClassContexts][2][kPivotSteps];
  entropy::AdaptiveBit refine[3][kMaxClass + 1];
  int prev[3] = {0, 0, 0};
};

// A nonzero residual's class k and refine bit are known: its sign and the k - 2 bits below the
// refine bit, from the bypass stream (Io::raw with a bypass attached), in one field when they
// fit. Shared by format 7's adaptive classes and format 13's tables.
template <class Io>
[[gnu::always_inline]] inline void code_sign_and_low_bits(Io& io, int k, int refine, uint64_t mag, int64_t& e) {
  uint64_t v = uint64_t{1} << (k - 1);
  if (k >= 2) v |= uint64_t(refine) << (k - 2);
  const int rest = k >= 2 ? k - 2 : 0;
  const uint64_t low = mag & ((uint64_t{1} << rest) - 1);
  bool neg;
  if (rest < 32) {
    const uint32_t f = uint32_t(io.raw(rest + 1, Io::kEncoding ? uint32_t((low << 1) | (e < 0)) : 0));
    neg = f & 1;
    v |= f >> 1;
  } else {
    neg = io.raw(1, Io::kEncoding && e < 0) != 0;
    v |= io.raw(32, uint32_t(low));
    v |= uint64_t{io.raw(rest - 32, uint32_t(low >> 32))} << 32;
  }
  e = neg ? -int64_t(v) : int64_t(v);
}

template <class Io>
int code_pivot_value(Io& io, PivotResidualModels& m, int g, int c, int pivot, int64_t& e) {
  const int ctx = std::min(pivot, kClassContexts - 1);
  const uint64_t mag = Io::kEncoding ? (e < 0 ? 0 - uint64_t(e) : uint64_t(e)) : 0;
  const int want = Io::kEncoding ? static_cast<int>(std::bit_width(mag)) : 0;
  int k = pivot;
  if (!io.bit(m.same[g][c][ctx], want == pivot)) {
    const bool up = pivot == 0 || (pivot < kMaxClass && io.bit(m.up[g][c][ctx], want > pivot));
    const int limit = up ? kMaxClass - pivot - 1 : pivot - 1;  // the largest distance - 1
    const int dist = Io::kEncoding ? (up ? want - pivot : pivot - want) - 1 : 0;
    entropy::AdaptiveBit* steps = m.step[g][c][ctx][up];
    int d = 0;
    while (d < limit && io.bit(steps[std::min(d, kPivotSteps - 1)], dist > d)) ++d;
    k = up ? pivot + 1 + d : pivot - 1 - d;
  }
  if (k == 0) {
    e = 0;
    return 0;
  }
  const int refine = k >= 2 ? io.bit(m.refine[c][k], (mag >> (k - 2)) & 1) : 0;
  code_sign_and_low_bits(io, k, refine, mag, e);
  return k;
}

template <class Io>
bool code_pivot_residual(Io& io, PivotResidualModels& m, int64_t e[3], int kind = 0) {
  const int g = m.shared ? 0 : pivot_group(kind);
  for (int c = 0; c < 3; ++c)
    m.prev[c] = code_pivot_value(io, m, g, m.shared ? 0 : c, c == 0 ? m.prev[0] : m.prev[c - 1], e[c]);
  return true;
}

}  // namespace quadzip::geom
