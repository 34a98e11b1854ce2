// An adaptive binary probability: 16-bit P(bit = 1) plus a hit count, updated as
// p += (y - p) / (n + 1.5) with n capped (design/entropy.md section 4: the cap 255 is within
// 0.3% of 1023 and 30 costs +2.8%). The division is a reciprocal table, so an update is one
// multiply and a shift.
#pragma once

#include <array>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace quadzip::entropy {

inline constexpr int kProbBits = 16;
inline constexpr uint32_t kProbOne = 1u << kProbBits;
inline constexpr uint32_t kProbMin = 16, kProbMax = kProbOne - 16;  // 12-bit-like floor; never zero width

template <int kLimit>
struct AdaptiveBitTable {
  static constexpr std::array<uint32_t, kLimit + 1> make() {
    std::array<uint32_t, kLimit + 1> t{};
    for (int n = 0; n <= kLimit; ++n) t[n] = static_cast<uint32_t>(65536.0 / (n + 1.5) + 0.5);
    return t;
  }
  static constexpr std::array<uint32_t, kLimit + 1> kRecip = make();
};

// All-zero bytes are the initial state (P(1) = 1/2, no hits), so large model tables can come
// from zeroed memory (see ZeroedArray) and cost nothing until a context is first used.
struct AdaptiveBit {
  static constexpr int kLimit = 255;
  uint16_t q = 0;  // P(1) in 1/65536, xor 0x8000
  uint8_t n = 0;

  uint32_t p() const { return q ^ 0x8000u; }
  void update(bool bit) {
    const int32_t p1 = int32_t(p());
    const int32_t target = bit ? int32_t(kProbMax) : int32_t(kProbMin);
    const int32_t delta =
        static_cast<int32_t>((int64_t(target - p1) * AdaptiveBitTable<kLimit>::kRecip[n]) >> 16);
    q = static_cast<uint16_t>(uint32_t(p1 + delta) ^ 0x8000u);
    if (n < kLimit) ++n;
  }
};

// What operator new does when memory runs out: throw, or abort where exceptions are off (the
// WebAssembly decoder, whose caller reports an abort as out of memory).
[[noreturn]] inline void out_of_memory() {
#if defined(__cpp_exceptions)
  throw std::bad_alloc();
#else
  std::abort();
#endif
}

// A fixed-size array of trivially constructible T whose initial state is all-zero bytes,
// allocated with calloc: the operating system hands out zero pages lazily.
template <class T>
class ZeroedArray {
 public:
  explicit ZeroedArray(size_t n) : p_(static_cast<T*>(std::calloc(n, sizeof(T)))) {
    if (!p_) out_of_memory();
  }
  ~ZeroedArray() { std::free(p_); }
  ZeroedArray(const ZeroedArray&) = delete;
  ZeroedArray& operator=(const ZeroedArray&) = delete;
  T& operator[](size_t i) { return p_[i]; }

 private:
  T* p_;
};

}  // namespace quadzip::entropy
