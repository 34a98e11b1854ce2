// Bypass bits: values that an adaptive model cannot predict (residual signs and the bits below
// a residual's leading two) written to a plain bit stream next to the range-coded one, so the
// decoder reads a whole field with one shift and mask instead of one range-coder step per bit.
// LSB first. The reader is safe on any input: past the end it yields zero bits, counted.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace quadzip::entropy {

class BitWriter {
 public:
  void put(uint32_t value, int n) {  // the low n bits of value, n <= 32
    acc_ |= uint64_t{value & mask(n)} << fill_;
    fill_ += n;
    while (fill_ >= 8) {
      out_.push_back(uint8_t(acc_));
      acc_ >>= 8;
      fill_ -= 8;
    }
  }
  std::vector<uint8_t> finish() {
    if (fill_ > 0) out_.push_back(uint8_t(acc_));
    acc_ = 0, fill_ = 0;
    return std::move(out_);
  }
  static uint32_t mask(int n) { return n >= 32 ? 0xffffffffu : (1u << n) - 1; }
  size_t bytes() const { return out_.size(); }  // written so far

 private:
  std::vector<uint8_t> out_;
  uint64_t acc_ = 0;
  int fill_ = 0;
};

class BitReader {
 public:
  explicit BitReader(std::span<const uint8_t> in)
      : p_(in.data()), end_(in.data() + in.size()), size_(in.size()) {}
  [[gnu::always_inline]] uint32_t get(int n) {  // n <= 32 (inline: see RangeDecoder::decode)
    if (fill_ < n) refill();
    read_ += n;
    const uint32_t v = uint32_t(acc_) & BitWriter::mask(n);
    acc_ >>= n;
    fill_ -= n;
    return v;
  }
  uint64_t bits_read() const { return read_; }
  size_t size() const { return size_; }
  // Bits read past the end of the input (0 for an intact stream).
  uint64_t overrun_bits() const { return missing_ > uint64_t(fill_) ? missing_ - fill_ : 0; }

 private:
  void refill() {
    if (std::endian::native == std::endian::little && end_ - p_ >= 8) {
      // The usual case: one unaligned load; the bits past the whole bytes taken are the next
      // bytes' own, so OR-ing them in again later changes nothing.
      uint64_t word;
      std::memcpy(&word, p_, 8);
      acc_ |= word << fill_;
      p_ += (63 - fill_) >> 3;
      fill_ |= 56;
      return;
    }
    while (fill_ <= 56) {
      if (p_ < end_) acc_ |= uint64_t{*p_++} << fill_;
      else missing_ += 8;
      fill_ += 8;
    }
  }
  const uint8_t* p_;
  const uint8_t* end_;
  uint64_t acc_ = 0;
  int fill_ = 0;
  uint64_t missing_ = 0;
  size_t size_;
  uint64_t read_ = 0;
};

}  // namespace quadzip::entropy
