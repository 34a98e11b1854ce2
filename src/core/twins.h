// Twins of directed edges by sorting, in O(n log n) without hashing: edge e runs from
// from(e) to to(e); twin[e] is an edge running back, or kNoTwin. Used wherever a face soup is
// linked into a corner table (delaunay2d's mesh and CDT checks, the corner-attribute predictor).
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace quadzip::core {

inline constexpr uint32_t kNoTwin = 0xffffffffu;

struct Twins {
  std::vector<uint32_t> twin;
  // The first two edges (in sorted order) that run the same way, or kNoTwin: not a manifold.
  uint32_t repeated_a = kNoTwin, repeated_b = kNoTwin;
};

template <class From, class To>
Twins match_twins(uint32_t count, From&& from, To&& to) {
  std::vector<std::pair<uint64_t, uint32_t>> keyed(count);
  for (uint32_t e = 0; e < count; ++e) keyed[e] = {(uint64_t{from(e)} << 32) | to(e), e};
  std::sort(keyed.begin(), keyed.end());
  Twins out;
  for (size_t i = 1; i < keyed.size() && out.repeated_a == kNoTwin; ++i)
    if (keyed[i].first == keyed[i - 1].first) out.repeated_a = keyed[i].second, out.repeated_b = keyed[i - 1].second;
  out.twin.assign(count, kNoTwin);
  for (uint32_t e = 0; e < count; ++e) {
    const uint64_t rev = (uint64_t{to(e)} << 32) | from(e);
    auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(rev, 0u));
    if (it != keyed.end() && it->first == rev) out.twin[e] = it->second;
  }
  return out;
}

}  // namespace quadzip::core
