// Forged sections for the decoder-hostility tests: one mutation of a section per call.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace quadzip::gen {

// Kind i % 5: a random byte, a flipped bit, a truncation, an inserted byte, or an inserted
// varint of about 2^32 (a huge count or id), at a random place.
inline std::vector<uint8_t> forge(std::mt19937& rng, std::vector<uint8_t> t, int i) {
  if (t.empty()) return t;
  const size_t at = rng() % t.size();
  switch (i % 5) {
    case 0: t[at] = uint8_t(rng()); break;
    case 1: t[at] ^= uint8_t(1u << (rng() % 8)); break;
    case 2: t.resize(at); break;
    case 3: t.insert(t.begin() + long(at), uint8_t(rng())); break;
    default: t.insert(t.begin() + long(at), {0xff, 0xff, 0xff, 0xff, 0x0f}); break;
  }
  return t;
}

}  // namespace quadzip::gen
