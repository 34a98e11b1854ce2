// The two Io sides of the forward face coder: one writes the answers it is given, the other
// reads them; both can add up the cost of what they code per category.
#pragma once

#include <cmath>

#include "connectivity/forward_face.h"
#include "entropy/range_coder.h"

namespace quadzip::conn {

inline double bit_cost(uint32_t p1, bool bit) {
  return -std::log2((bit ? p1 : entropy::kProbOne - p1) / double(entropy::kProbOne));
}

struct CostMeter {
  double* cost = nullptr;  // kCostKinds entries, or null when not measuring
  int kind = kCostOps;
  void add_bit(uint32_t p1, bool b) { if (cost) cost[kind] += bit_cost(p1, b); }
  void add_uniform(uint32_t n) { if (cost && n > 1) cost[kind] += std::log2(double(n)); }
};

struct EncodeIo {
  static constexpr bool kEncoding = true;
  entropy::RangeEncoder rc;
  CostMeter meter;
  bool bit(entropy::AdaptiveBit& m, bool v) {
    meter.add_bit(m.p(), v);
    rc.encode(v, m);
    return v;
  }
  uint32_t uniform(uint32_t n, uint32_t v) {
    meter.add_uniform(n);
    rc.encode_uniform(v, n);
    return v;
  }
  void set_cost(int kind) { meter.kind = kind; }
  void fail() {}
};

struct DecodeIo {
  static constexpr bool kEncoding = false;
  explicit DecodeIo(std::span<const uint8_t> in) : rc(in) {}
  entropy::RangeDecoder rc;
  CostMeter meter;
  bool failed = false;
  bool bit(entropy::AdaptiveBit& m, bool) {
    const uint32_t p = m.p();
    const bool b = rc.decode(m);
    meter.add_bit(p, b);
    return b;
  }
  uint32_t uniform(uint32_t n, uint32_t) {
    meter.add_uniform(n);
    return n <= 1 ? 0 : rc.decode_uniform(n);
  }
  void set_cost(int kind) { meter.kind = kind; }
  void fail() { failed = true; }
};

// Gates of a coded face by the run rule, pushed in descending local index (nearest pops first).
inline void push_run_gates(std::vector<uint32_t>& stack, const FaceResult& r,
                           const std::vector<uint8_t>& hole_vis, const std::vector<uint8_t>& hole_bnd) {
  const uint8_t* vis = r.hole ? hole_vis.data() : r.vis;
  const uint8_t* bnd = r.hole ? hole_bnd.data() : r.bnd;
  const size_t first = stack.size();
  for_each_run_gate(
      r.k, [&](uint32_t i) { return vis[i] != 0; }, [&](uint32_t i) { return bnd[i] != 0; },
      [&](uint32_t i) { stack.push_back(r.base + i); });
  std::reverse(stack.begin() + static_cast<ptrdiff_t>(first), stack.end());
}

}  // namespace quadzip::conn
