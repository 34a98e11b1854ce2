// Prediction residuals (design/geometry.md section 1): per coordinate, the class k = bit length
// of |e| from an adaptive binary tree whose context is (coordinate, class of the previous
// coordinate; for x, the previous vertex's x class), then a raw sign, one adaptive bit below the
// leading one per (coordinate, k), and the remaining k - 2 bits raw. Both directions.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>

#include "entropy/coder_io.h"

namespace quadzip::geom {

inline constexpr int kMaxClass = 62;    // |e| < 2^62
inline constexpr int kClassContexts = 24;

struct ResidualModels {
  entropy::AdaptiveBit cls[3][kClassContexts][64];
  entropy::AdaptiveBit refine[3][kMaxClass + 1];
  int prev[3] = {0, 0, 0};  // last class per coordinate
};

// One residual: its class from the 64-node tree `tree`, then sign, refine bit (`refine`, indexed
// by class) and raw bits. Returns the class, or -1 for a class no encoder writes. Shared by
// every residual coder (positions, attributes, colours), which differ only in contexts.
template <class Io>
int code_value(Io& io, entropy::AdaptiveBit* tree, entropy::AdaptiveBit* refine, int64_t& e) {
  const uint64_t mag = Io::kEncoding ? (e < 0 ? 0 - uint64_t(e) : uint64_t(e)) : 0;
  const int want = Io::kEncoding ? static_cast<int>(std::bit_width(mag)) : 0;
  uint32_t node = 1;
  for (int level = 5; level >= 0; --level) node = 2 * node + io.bit(tree[node], (want >> level) & 1);
  const int k = int(node - 64);
  if (k > kMaxClass) return -1;
  if (k == 0) {
    e = 0;
    return 0;
  }
  const bool neg = io.raw(1, Io::kEncoding && e < 0) != 0;
  uint64_t v = uint64_t{1} << (k - 1);
  if (k >= 2) {
    v |= uint64_t{io.bit(refine[k], (mag >> (k - 2)) & 1)} << (k - 2);
    const int rest = k - 2;
    const uint64_t low = mag & ((uint64_t{1} << rest) - 1);
    v |= entropy::code_raw(io, std::min(rest, 32), low & 0xffffffffu);
    if (rest > 32) v |= entropy::code_raw(io, rest - 32, low >> 32) << 32;
  }
  e = neg ? -int64_t(v) : int64_t(v);
  return k;
}

// Codes one vertex's residual (3 values). Returns false on a class no encoder writes.
template <class Io>
bool code_residual(Io& io, ResidualModels& m, int64_t e[3]) {
  for (int c = 0; c < 3; ++c) {
    const int ctx = std::min(c == 0 ? m.prev[0] : m.prev[c - 1], kClassContexts - 1);
    const int k = code_value(io, m.cls[c][ctx], m.refine[c], e[c]);
    if (k < 0) return false;
    m.prev[c] = k;
  }
  return true;
}

}  // namespace quadzip::geom

namespace quadzip::geom {

// Format 7's residuals (FORMAT.md 6.5): the same classes, contexts and refine bit as above, but
// the class is binarised around a pivot, the previous class in the context (uncapped): "same",
// then "up", then the distance beyond one in unary, each step an adaptive bit. Any adaptive
// binarisation models the same distributions; this one takes 2-3 decisions for a typical class
// instead of the tree's 6. Signs and the bits below the refine bit go to the bypass stream
// (Io::raw with a bypass attached), one read per value.
inline constexpr int kPivotSteps = 16;

struct PivotResidualModels {
  entropy::AdaptiveBit same[3][kClassContexts];
  entropy::AdaptiveBit up[3][kClassContexts];
  entropy::AdaptiveBit step[3][kClassContexts][2][kPivotSteps];
  entropy::AdaptiveBit refine[3][kMaxClass + 1];
  int prev[3] = {0, 0, 0};
};

// A nonzero residual's class k and refine bit are known: its sign and the k - 2 bits below the
// refine bit, from the bypass stream (Io::raw with a bypass attached), in one field when they
// fit. Shared by format 7's adaptive classes and format 8's tables.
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
int code_pivot_value(Io& io, PivotResidualModels& m, int c, int pivot, int64_t& e) {
  const int ctx = std::min(pivot, kClassContexts - 1);
  const uint64_t mag = Io::kEncoding ? (e < 0 ? 0 - uint64_t(e) : uint64_t(e)) : 0;
  const int want = Io::kEncoding ? static_cast<int>(std::bit_width(mag)) : 0;
  int k = pivot;
  if (!io.bit(m.same[c][ctx], want == pivot)) {
    const bool up = pivot == 0 || (pivot < kMaxClass && io.bit(m.up[c][ctx], want > pivot));
    const int limit = up ? kMaxClass - pivot - 1 : pivot - 1;  // the largest distance - 1
    const int dist = Io::kEncoding ? (up ? want - pivot : pivot - want) - 1 : 0;
    entropy::AdaptiveBit* steps = m.step[c][ctx][up];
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
bool code_pivot_residual(Io& io, PivotResidualModels& m, int64_t e[3]) {
  for (int c = 0; c < 3; ++c) m.prev[c] = code_pivot_value(io, m, c, c == 0 ? m.prev[0] : m.prev[c - 1], e[c]);
  return true;
}

}  // namespace quadzip::geom
