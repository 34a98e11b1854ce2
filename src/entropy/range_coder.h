// A binary range coder (the carry-less-with-cache scheme of LZMA: 32-bit range, 64-bit low,
// byte output with carry propagation) driven by 16-bit probabilities. Also uniform values and
// adaptive Elias-gamma integers built on it.
//
// The decoder is safe on any input: reading past the end yields zero bytes (counted, so the
// caller can reject a stream that needed more than it had), never out-of-bounds memory.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "entropy/adaptive_bit.h"

namespace quadzip::entropy {

class RangeEncoder {
 public:
  void encode(bool bit, uint32_t p1) {  // p1 = P(bit = 1) in 1/65536
    const uint32_t bound = (range_ >> kProbBits) * p1;
    if (bit) {
      range_ = bound;
    } else {
      low_ += bound;
      range_ -= bound;
    }
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      shift_low();
    }
  }
  void encode(bool bit, AdaptiveBit& m) {
    encode(bit, m.p());
    m.update(bit);
  }
  // value in [0, n), n >= 1, each equally likely. n < 2^16 per call; larger ranges are split.
  void encode_uniform(uint32_t value, uint32_t n) {
    while (n > 0xffff) {  // top part first, then the low 16 bits
      encode_uniform_small(value & 0xffff, 0x10000);
      value >>= 16;
      n = (n + 0xffff) >> 16;
    }
    encode_uniform_small(value, n);
  }
  // Flushes with as few bytes as possible: the decoder reads missing trailing bytes as zero,
  // so we pick the value in [low, low + range) with the most trailing zero bytes.
  // n raw bits (n <= 32), most significant first, each by halving the range: no division.
  void encode_direct(uint32_t value, int n) {
    for (int i = n - 1; i >= 0; --i) {
      range_ >>= 1;
      if ((value >> i) & 1) low_ += range_;
      while (range_ < (1u << 24)) {
        range_ <<= 8;
        shift_low();
      }
    }
  }
  std::vector<uint8_t> finish() {
    int n = 4;
    for (int bytes = 1; bytes <= 4; ++bytes) {
      const uint64_t unit = uint64_t{1} << (32 - 8 * bytes);
      const uint64_t v = (low_ + unit - 1) & ~(unit - 1);
      if (v >= low_ && v < low_ + range_) {
        low_ = v;
        n = bytes;
        break;
      }
    }
    for (int i = 0; i <= n; ++i) shift_low();
    while (!out_.empty() && out_.back() == 0 && trailing_zeros_dropped_ < 4) {
      out_.pop_back();  // only bytes the decoder would read as zero anyway
      ++trailing_zeros_dropped_;
    }
    return std::move(out_);
  }

 private:
  void encode_uniform_small(uint32_t value, uint32_t n) {
    if (n <= 1) return;
    const uint32_t r = range_ / n;
    low_ += uint64_t{r} * value;
    range_ = r;
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      shift_low();
    }
  }
  void shift_low() {
    if (static_cast<uint32_t>(low_) < 0xff000000u || (low_ >> 32) != 0) {
      const uint8_t carry = static_cast<uint8_t>(low_ >> 32);
      if (have_cache_) out_.push_back(static_cast<uint8_t>(cache_ + carry));
      for (; pending_ff_ > 0; --pending_ff_) out_.push_back(static_cast<uint8_t>(0xff + carry));
      cache_ = static_cast<uint8_t>(low_ >> 24);
      have_cache_ = true;
    } else {
      ++pending_ff_;
    }
    low_ = (low_ & 0x00ffffffu) << 8;
  }
  uint64_t low_ = 0;
  uint32_t range_ = 0xffffffffu;
  uint8_t cache_ = 0;
  bool have_cache_ = false;
  uint64_t pending_ff_ = 0;
  int trailing_zeros_dropped_ = 0;
  std::vector<uint8_t> out_;
};

class RangeDecoder {
 public:
  explicit RangeDecoder(std::span<const uint8_t> in) : in_(in) {
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }
  // The hot three are forced inline: the browser build compiles most files for size, and
  // LTO kept one out-of-line copy that the decoding loops called (10 % of its decode).
  [[gnu::always_inline]] bool decode(uint32_t p1) {
    const uint32_t bound = (range_ >> kProbBits) * p1;
    // Branch-free (conditional moves): the bit is data, a branch on it mispredicts often, and
    // the caller branches on it anyway.
    const bool bit = code_ < bound;
    const uint32_t taken = bit ? 0 : bound;
    code_ -= taken;
    range_ = bit ? bound : range_ - bound;
    normalize();
    return bit;
  }
  [[gnu::always_inline]] bool decode(AdaptiveBit& m) {
    const bool bit = decode(m.p());
    m.update(bit);
    return bit;
  }
  uint32_t decode_uniform(uint32_t n) {
    const uint32_t total = n;
    uint32_t value = 0;
    int shift = 0;
    while (n > 0xffff) {  // mirrors encode_uniform: low 16-bit chunks first, the top part last
      value |= decode_uniform_small(0x10000) << shift;
      shift += 16;
      n = (n + 0xffff) >> 16;
    }
    value |= decode_uniform_small(n) << shift;
    return value < total ? value : total - 1;  // only corrupt input reaches the clamp
  }
  uint32_t decode_direct(int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) {
      range_ >>= 1;
      const uint32_t bit = code_ >= range_;
      code_ -= range_ & (0u - bit);
      v = (v << 1) | bit;
      normalize();
    }
    return v;
  }
  // Bytes the decoder had to invent past the end of its input (0 for an intact stream, at most
  // the 4 look-ahead bytes of a stream that ends exactly).
  size_t overrun() const { return overrun_; }

 private:
  uint32_t decode_uniform_small(uint32_t n) {
    if (n <= 1) return 0;
    const uint32_t r = range_ / n;
    uint32_t v = code_ / r;
    if (v >= n) v = n - 1;  // only on corrupt input
    code_ -= v * r;
    range_ = r;
    normalize();
    return v;
  }
  [[gnu::always_inline]] void normalize() {
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }
  uint8_t next_byte() {
    if (pos_ < in_.size()) return in_[pos_++];
    ++overrun_;
    return 0;
  }
  std::span<const uint8_t> in_;
  size_t pos_ = 0;
  size_t overrun_ = 0;
  uint32_t code_ = 0;
  uint32_t range_ = 0xffffffffu;
};

}  // namespace quadzip::entropy
