// Static-table rANS (range asymmetric numeral systems, as in ryg_rans and zstd's FSE family):
// symbols with per-section frequency tables summing to 2^12, two interleaved 32-bit states
// sharing one stream of 16-bit words. Where an adaptive binary coder takes several dependent
// decisions per symbol, this takes one table lookup and one multiply, and the two states let
// one symbol's state update overlap the next one's lookup.
//
// The encoder codes symbols in reverse (rANS is last in, first out), so it is handed the whole
// sequence at once. The decoder is safe on any input: words read past the end are zero
// (counted: overrun()), and finished() says whether the stream ended exactly as an encoder's
// does (both states back at their initial value, every word read).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace quadzip::entropy {

inline constexpr int kRansTableBits = 12;
inline constexpr uint32_t kRansTableTotal = 1u << kRansTableBits;
inline constexpr uint32_t kRansLow = 1u << 16;  // states live in [2^16, 2^32)

// Frequencies summing to kRansTableTotal from counts, every counted symbol at least 1 (so it
// stays codable), the rest as close to proportional as the rounding allows. At most
// kRansTableTotal counts may be nonzero; if none is, every frequency is 0 (no table).
std::vector<uint16_t> normalize_counts(std::span<const uint64_t> counts);

// The cumulative start of every symbol: start[s] = sum of freq[t] for t < s.
inline std::vector<uint16_t> starts_of(std::span<const uint16_t> freq) {
  std::vector<uint16_t> start(freq.size());
  uint32_t sum = 0;
  for (size_t s = 0; s < freq.size(); ++s) start[s] = uint16_t(sum), sum += freq[s];
  return start;
}

class RansWriter {
 public:
  // Codes one symbol on state x (one of the two), given its start and frequency.
  void put(uint32_t& x, uint32_t start, uint32_t freq) {
    // x must end in [2^16, 2^32): shift out a word first if it would leave it (never for a
    // symbol of frequency 2^12, which costs nothing and leaves x as it is).
    if (uint64_t{x} >= (uint64_t{freq} << (32 - kRansTableBits))) {
      words_.push_back(uint16_t(x));
      x >>= 16;
    }
    x = ((x / freq) << kRansTableBits) + (x % freq) + start;
  }
  // The stream: the states the decoder starts from (x0, then x1, high word first), then the
  // words in the order the decoder reads them; as little-endian 16-bit words.
  std::vector<uint8_t> finish(uint32_t x0, uint32_t x1) {
    words_.push_back(uint16_t(x1)), words_.push_back(uint16_t(x1 >> 16));
    words_.push_back(uint16_t(x0)), words_.push_back(uint16_t(x0 >> 16));
    std::vector<uint8_t> out(2 * words_.size());
    for (size_t i = 0, n = words_.size(); i < n; ++i) {
      const uint16_t w = words_[n - 1 - i];
      out[2 * i] = uint8_t(w), out[2 * i + 1] = uint8_t(w >> 8);
    }
    words_.clear();
    return out;
  }

 private:
  std::vector<uint16_t> words_;
};

class RansReader {
 public:
  explicit RansReader(std::span<const uint8_t> in) : p_(in.data()), end_(in.data() + (in.size() & ~size_t{1})) {
    odd_ = in.size() & 1;
    for (uint32_t& x : x_) x = word() << 16, x |= word();
  }
  // The states' slot (the low table bits) for the next symbol, on state `which` (0 or 1).
  uint32_t slot(int which) const { return x_[which] & (kRansTableTotal - 1); }
  // Consumes the symbol of that slot, whose start and frequency the caller looked up.
  void advance(int which, uint32_t start, uint32_t freq) {
    uint32_t x = freq * (x_[which] >> kRansTableBits) + slot(which) - start;
    if (x < kRansLow) x = (x << 16) | word();
    x_[which] = x;
  }
  // Words invented past the end of the input (0 for an intact stream).
  uint64_t overrun() const { return missing_; }
  // The stream was exactly an encoder's: both states back at kRansLow, nothing left over.
  bool finished() const { return x_[0] == kRansLow && x_[1] == kRansLow && p_ == end_ && !odd_ && !missing_; }

 private:
  uint32_t word() {
    if (p_ == end_) return ++missing_, 0;
    const uint32_t w = uint32_t(p_[0]) | uint32_t(p_[1]) << 8;
    p_ += 2;
    return w;
  }
  const uint8_t* p_;
  const uint8_t* end_;
  bool odd_;
  uint32_t x_[2];
  uint64_t missing_ = 0;
};

}  // namespace quadzip::entropy
