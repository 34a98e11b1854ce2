// Lossless float <-> integer maps shared by the geometry, attribute, colour and planar coders: the order-preserving integer
// of a float's bits, and the decimal grid (x = n * 10^-d as an OBJ reader rounds it).
#pragma once

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>

namespace quadzip::core {

inline uint32_t float_bits(float f) { return std::bit_cast<uint32_t>(f); }
inline uint32_t ord(float f) {
  const uint32_t u = float_bits(f);
  return u >> 31 ? ~u : u | 0x80000000u;
}
inline float unord(uint32_t o) { return std::bit_cast<float>(o >> 31 ? o & 0x7fffffffu : ~o); }

// n * 10^-decimals as the OBJ reader would have parsed its text: one correct rounding.
inline float decimal_to_float(int64_t n, uint32_t decimals) {
  char buf[48];
  auto r = std::to_chars(buf, buf + 24, n);
  *r.ptr++ = 'e';
  *r.ptr++ = '-';
  r = std::to_chars(r.ptr, buf + sizeof buf, decimals);
  float f = 0;
  std::from_chars(buf, r.ptr, f);
  return f;
}
inline constexpr double kPow10[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
inline constexpr uint32_t kMaxDecimals = 9;
inline constexpr double kDecimalLimit = 1e15;  // |n| bound; keeps residuals far from overflow
inline constexpr int64_t kDecimalMax = 999999999999999, kDecimalMin = -kDecimalMax;

// The grid integer of x (also for escaped values, as a prediction input); 0 off range.
inline int64_t decimal_of(float x, uint32_t d) {
  const double s = double(x) * kPow10[d];
  return std::isfinite(s) && std::fabs(s) < kDecimalLimit ? std::llround(s) : 0;
}
inline bool on_grid(float x, uint32_t d) {
  return std::isfinite(x) && float_bits(decimal_to_float(decimal_of(x, d), d)) == float_bits(x);
}

}  // namespace quadzip::core
