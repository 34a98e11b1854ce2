// Adaptive Elias-gamma integers: the bit length in unary with one adaptive bit per position,
// then the bits below the leading one raw. Written once for both directions on any
// Io with bit(model, value) and raw(n, value) (see connectivity/forward_face.h).
#pragma once

#include <array>
#include <bit>
#include <cstdint>

#include "entropy/adaptive_bit.h"

namespace quadzip::entropy {

struct AdaptiveGamma {
  std::array<AdaptiveBit, 33> unary{};
};

// Encoding: codes x and returns it. Decoding (x ignored): returns the value read, or calls
// io.fail() on a length no encoder writes.
template <class Io>
uint32_t code_gamma(Io& io, AdaptiveGamma& g, uint32_t x) {
  const uint64_t v = uint64_t{x} + 1;
  const int want = Io::kEncoding ? 63 - std::countl_zero(v) : 0;
  int nb = 0;
  while (io.bit(g.unary[nb], nb < want)) {
    if (++nb >= 32) {
      io.fail();
      return 0;
    }
  }
  uint64_t r = uint64_t{1} << nb;
  if (nb) r += io.raw(nb, static_cast<uint32_t>(v - r));
  return static_cast<uint32_t>(r - 1);
}

}  // namespace quadzip::entropy
