// The decimal grid's conversion without a floating-point parser (the WebAssembly build's) gives
// exactly the float that parsing the text gives, ties included.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "core/float_grid.h"

using quadzip::core::decimal_to_float_exact;

namespace {

float parsed(int64_t n, uint32_t d) {
  const std::string text = std::to_string(n) + "e-" + std::to_string(d);
  float f = 0;
  std::from_chars(text.data(), text.data() + text.size(), f);
  return f;
}

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace

TEST(FloatGrid, ExactDecimalConversionMatchesTheParser) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 400000; ++i) {
    const uint32_t d = uint32_t(rng() % 10);
    const int magnitude_bits = int(rng() % 50) + 1;
    int64_t n = int64_t(rng() & ((uint64_t(1) << magnitude_bits) - 1));
    if (rng() & 1) n = -n;
    ASSERT_EQ(bits(decimal_to_float_exact(n, d)), bits(parsed(n, d))) << n << "e-" << d;
  }
  for (int64_t n : {int64_t(0), int64_t(1), int64_t(-1), int64_t(999999999999999), int64_t(-999999999999999)})
    for (uint32_t d = 0; d <= 9; ++d) ASSERT_EQ(bits(decimal_to_float_exact(n, d)), bits(parsed(n, d))) << n << "e-" << d;
}

TEST(FloatGrid, ExactDecimalConversionRoundsTiesToEven) {
  // Midpoints between neighbouring floats in [2^16, 2^22), written with 8 decimals exactly
  // (their last bit is 2^-8 and 10^8 = 2^8 * 5^8): the parser and the integer path agree, and
  // half of them round down (even mantissa below), half up.
  std::mt19937 rng(5);
  int up = 0, down = 0;
  for (int i = 0; i < 20000; ++i) {
    const float f = std::ldexp(1.0f + float(rng() % (1u << 23)) / float(1u << 23), 16 + int(rng() % 6));
    const float g = std::nextafter(f, 1e30f);
    const double mid = (double(f) + double(g)) / 2;  // exact in double
    const int64_t n = std::llround(mid * 1e8);
    ASSERT_EQ(double(n), mid * 1e8);  // exactly a decimal with 8 places
    const float r = decimal_to_float_exact(n, 8);
    ASSERT_EQ(bits(r), bits(parsed(n, 8))) << n;
    ASSERT_TRUE(r == f || r == g);
    ASSERT_EQ(bits(r) & 1, 0u) << "ties go to the even mantissa";
    (r == f ? down : up)++;
  }
  EXPECT_GT(up, 5000);
  EXPECT_GT(down, 5000);
}
