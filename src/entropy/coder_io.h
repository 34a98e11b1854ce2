// The two sides of every symbol coder: EncodeIo writes the answers it is handed, DecodeIo reads
// them. Coders are templates over an Io (connectivity/forward_face.h, geometry/position_coder.h)
// so that the encoder and decoder run the same code. Both can add up the cost of what they
// code, per category, for reports.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include "entropy/bypass_bits.h"
#include "entropy/range_coder.h"

namespace quadzip::entropy {

inline double bit_cost(uint32_t p1, bool bit) {
  return -std::log2((bit ? p1 : kProbOne - p1) / double(kProbOne));
}

struct CostMeter {
  double* cost = nullptr;  // kCostKinds entries, or null when not measuring
  int kind = 0;
  void add_bit(uint32_t p1, bool b) { if (cost) cost[kind] += bit_cost(p1, b); }
  void add_uniform(uint32_t n) { if (cost && n > 1) cost[kind] += std::log2(double(n)); }
};

struct EncodeIo {
  static constexpr bool kEncoding = true;
  RangeEncoder rc;
  CostMeter meter;
  BitWriter* bypass = nullptr;  // when set, raw bits go there instead of through rc
  // When set, a second stream that gets every decision too, with the same probabilities (the
  // model is updated once): one pass codes a geometry section two ways (geometry_codec.cpp).
  RangeEncoder* twin = nullptr;
  bool bit(AdaptiveBit& m, bool v) {
    meter.add_bit(m.p(), v);
    if (twin) twin->encode(v, m.p());
    rc.encode(v, m);
    return v;
  }
  uint32_t uniform(uint32_t n, uint32_t v) {
    meter.add_uniform(n);
    if (twin) twin->encode_uniform(v, n);
    rc.encode_uniform(v, n);
    return v;
  }
  uint32_t raw(int n, uint32_t v) {
    if (meter.cost) meter.cost[meter.kind] += n;
    if (bypass) {
      bypass->put(v, n);
    } else {
      if (twin) twin->encode_direct(v, n);
      rc.encode_direct(v, n);
    }
    return v;
  }
  void set_cost(int kind) { meter.kind = kind; }
  void fail() {}
};

struct DecodeIo {
  static constexpr bool kEncoding = false;
  explicit DecodeIo(std::span<const uint8_t> in) : rc(in) {}
  RangeDecoder rc;
  CostMeter meter;
  BitReader* bypass = nullptr;  // as EncodeIo::bypass
  bool failed = false;
  bool bit(AdaptiveBit& m, bool) {
    const uint32_t p = m.p();
    const bool b = rc.decode(m);
    meter.add_bit(p, b);
    return b;
  }
  uint32_t uniform(uint32_t n, uint32_t) {
    meter.add_uniform(n);
    return n <= 1 ? 0 : rc.decode_uniform(n);
  }
  [[gnu::always_inline]] uint32_t raw(int n, uint32_t) {
    if (meter.cost) meter.cost[meter.kind] += n;
    return bypass ? bypass->get(n) : rc.decode_direct(n);
  }
  void set_cost(int kind) { meter.kind = kind; }
  void fail() { failed = true; }
  // The input ran out: more than the range decoder's look-ahead invented, or any bypass bit.
  bool ran_out() const { return rc.overrun() > 8 || (bypass && bypass->overrun_bits() > 0); }
};

// Raw bits (n <= 32), most significant first, without division.
template <class Io>
uint64_t code_raw(Io& io, int n, uint64_t value) {
  return n > 0 ? io.raw(n, uint32_t(value)) : 0;
}

}  // namespace quadzip::entropy
