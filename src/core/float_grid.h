// Lossless float <-> integer maps shared by the geometry, attribute, colour and planar coders: the order-preserving integer
// of a float's bits, and the decimal grid (x = n * 10^-d as an OBJ reader rounds it).
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <span>

namespace quadzip::core {

// std::bit_cast, which the libc++ of Debian's emscripten (3.1.6) lacks; the builtin is what
// both standard libraries implement it with.
template <class To, class From>
constexpr To bit_cast(const From& from) {
  static_assert(sizeof(To) == sizeof(From));
  return __builtin_bit_cast(To, from);
}

inline uint32_t float_bits(float f) { return bit_cast<uint32_t>(f); }
inline uint32_t ord(float f) {
  const uint32_t u = float_bits(f);
  return u >> 31 ? ~u : u | 0x80000000u;
}
inline float unord(uint32_t o) { return bit_cast<float>(o >> 31 ? o & 0x7fffffffu : ~o); }

// n * 10^-decimals correctly rounded to float (to nearest, ties to even) by integer arithmetic
// alone: the same float as parsing the text "<n>e-<decimals>". For |n| < 2^50 and decimals <= 9
// (the grid's range), where neither overflow nor subnormals can occur.
__extension__ typedef unsigned __int128 u128;  // GCC's and Clang's, wasm32 included

inline float decimal_to_float_exact(int64_t n, uint32_t decimals) {
  if (n == 0) return 0.0f;
  const bool negative = n < 0;
  const u128 magnitude = negative ? uint64_t(-n) : uint64_t(n);
  uint64_t ten = 1;
  for (uint32_t i = 0; i < decimals; ++i) ten *= 10;
  // magnitude * 2^k / ten with at least 26 bits in the quotient, the rest as a sticky remainder
  const int k = 26 + (64 - __builtin_clzll(ten)) - (64 - __builtin_clzll(uint64_t(magnitude)));
  const int shift = k > 0 ? k : 0;
  const u128 scaled = magnitude << shift;
  const u128 q = scaled / ten;
  const bool sticky = scaled % ten != 0;
  const int bits = 128 - (uint64_t(q >> 64) ? __builtin_clzll(uint64_t(q >> 64)) : 64 + __builtin_clzll(uint64_t(q)));
  const int drop = bits - 24;  // >= 2
  uint64_t mantissa = uint64_t(q >> drop);
  const u128 rest = q & ((u128(1) << drop) - 1), half = u128(1) << (drop - 1);
  if (rest > half || (rest == half && (sticky || (mantissa & 1)))) ++mantissa;
  const float f = std::ldexp(float(mantissa), drop - shift);  // mantissa <= 2^24: exact
  return negative ? -f : f;
}

// n * 10^-decimals as the OBJ reader would have parsed its text: one correct rounding.
inline float decimal_to_float(int64_t n, uint32_t decimals) {
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
  char buf[48];
  auto r = std::to_chars(buf, buf + 24, n);
  *r.ptr++ = 'e';
  *r.ptr++ = '-';
  r = std::to_chars(r.ptr, buf + sizeof buf, decimals);
  float f = 0;
  std::from_chars(buf, r.ptr, f);
  return f;
#else  // a standard library without floating-point from_chars (emscripten's libc++); the test
       // FloatGrid.ExactDecimalConversionMatchesTheParser holds it to from_chars bit for bit
  return decimal_to_float_exact(n, decimals);
#endif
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

// The smallest number of decimals whose grid holds at least 98 % of the values, or -1: -0
// counts as on it (it escapes in two adaptive bits; exporters write "-0" for a fifth of a
// grid's zeros, or all of them). sample > 0: only about that many values, evenly spread, are
// looked at (the positions' first guess); 0: every one.
inline int smallest_decimal_grid(std::span<const float> values, size_t sample = 0) {
  if (values.empty()) return -1;
  const size_t step = sample ? std::max<size_t>(1, values.size() / sample) : 1;
  for (uint32_t d = 0; d <= kMaxDecimals; ++d) {
    size_t hits = 0, n = 0;
    for (size_t i = 0; i < values.size(); i += step, ++n) hits += on_grid(values[i], d) || float_bits(values[i]) == 0x80000000u;
    if (hits * 100 >= n * 98) return int(d);
  }
  return -1;
}

}  // namespace quadzip::core
