// Class-tree residuals (design/geometry.md section 1; FORMAT.md 6.2), shared by the attribute,
// colour and delaunay2d coders: per coordinate, the class k = bit length
// of |e| from an adaptive binary tree whose context is (coordinate, class of the previous
// coordinate; for x, the previous vertex's x class), then a raw sign, one adaptive bit below the
// leading one per (coordinate, k), and the remaining k - 2 bits raw. Both directions.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>

#include "entropy/coder_io.h"

namespace quadzip::entropy {

inline constexpr int kMaxClass = 62;    // |e| < 2^62
inline constexpr int kClassContexts = 24;

struct ResidualModels {
  AdaptiveBit cls[3][kClassContexts][64];
  AdaptiveBit refine[3][kMaxClass + 1];
  int prev[3] = {0, 0, 0};  // last class per coordinate
};

// One residual: its class from the 64-node tree `tree`, then sign, refine bit (`refine`, indexed
// by class) and raw bits. Returns the class, or -1 for a class no encoder writes. Shared by
// every residual coder (positions, attributes, colours), which differ only in contexts.
template <class Io>
int code_value(Io& io, AdaptiveBit* tree, AdaptiveBit* refine, int64_t& e) {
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

}  // namespace quadzip::entropy
