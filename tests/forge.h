// Forged sections for the decoder-hostility tests: one mutation of a section per call.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "stream/container.h"
#include "quadzip/quadzip.h"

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

// Decodes `stream` `count` times with its section `id` forged (the other sections as they
// are), hands every mesh that decodes to `check` with the forged bytes, and returns how many
// were rejected.
inline int forged_sweep(std::mt19937& rng, const std::vector<uint8_t>& stream, SectionId id, int count,
                        const std::function<void(const Mesh&, const std::vector<uint8_t>&)>& check) {
  auto c = read_container(stream);
  if (!c.ok()) return -1;
  std::vector<Section> sections = c.value().sections;
  sections.insert(sections.end(), c.value().optional.begin(), c.value().optional.end());
  size_t target = sections.size();
  for (size_t k = 0; k < sections.size(); ++k)
    if (sections[k].id == uint8_t(id)) target = k;
  if (target == sections.size()) return -1;
  const std::vector<uint8_t> original(sections[target].bytes.begin(), sections[target].bytes.end());
  int rejected = 0;
  for (int i = 0; i < count; ++i) {
    const std::vector<uint8_t> t = forge(rng, original, i);
    sections[target].bytes = t;
    auto d = decode(write_container(sections, c.value().major, c.value().minor));
    if (!d.ok()) {
      ++rejected;
      continue;
    }
    check(d.value(), t);
  }
  return rejected;
}

}  // namespace quadzip::gen
