// Twins of directed edges without hashing: edge e runs from from(e) to to(e); twin[e] is the
// lowest-numbered edge running back, or kNoTwin. Used wherever a face soup is linked into a
// corner table (delaunay2d's mesh and CDT checks, the corner-attribute coders).
//
// Edges are bucketed by start vertex (a counting sort, stable) and each bucket sorted by end
// vertex, so a twin is a search in one small bucket: O(n log valence), where sorting all n
// (key, edge) pairs cost O(n log n) and was a sixth of a textured mesh's decode. Vertex ids far
// beyond the edge count (possible only for forged input) take the sorting path instead, so the
// bucket array never outgrows the edges.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace quadzip::core {

inline constexpr uint32_t kNoTwin = 0xffffffffu;

struct Twins {
  std::vector<uint32_t> twin;
  // The first two edges (in (from, to, edge) order) that run the same way, or kNoTwin: not a
  // manifold. repeated_b is the lower-numbered of the two.
  uint32_t repeated_a = kNoTwin, repeated_b = kNoTwin;
};

// The same result by sorting every (from, to) key: the reference, and the path for sparse ids.
template <class From, class To>
Twins match_twins_by_sorting(uint32_t count, From&& from, To&& to) {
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

template <class From, class To>
Twins match_twins(uint32_t count, From&& from, To&& to) {
  uint64_t largest = 0;  // start vertex + 1
  for (uint32_t e = 0; e < count; ++e) largest = std::max<uint64_t>(largest, uint64_t{from(e)} + 1);
  if (largest > 2 * uint64_t{count} + 1024) return match_twins_by_sorting(count, from, to);
  const uint32_t top = static_cast<uint32_t>(largest);
  struct Out {
    uint32_t to, edge;
    bool operator<(const Out& o) const { return to < o.to || (to == o.to && edge < o.edge); }
  };
  std::vector<uint32_t> start(size_t{top} + 1, 0);
  for (uint32_t e = 0; e < count; ++e) ++start[from(e) + 1];
  for (uint32_t v = 0; v < top; ++v) start[v + 1] += start[v];
  std::vector<Out> out(count);
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t e = 0; e < count; ++e) out[fill[from(e)]++] = {to(e), e};
  }
  for (uint32_t v = 0; v < top; ++v)
    if (start[v + 1] - start[v] > 1) std::sort(out.begin() + start[v], out.begin() + start[v + 1]);
  Twins result;
  // Buckets in vertex order, each in (to, edge) order: the whole array is in key order.
  for (uint32_t v = 0; v < top && result.repeated_a == kNoTwin; ++v)
    for (uint32_t i = start[v] + 1; i < start[v + 1]; ++i)
      if (out[i].to == out[i - 1].to) {
        result.repeated_a = out[i].edge, result.repeated_b = out[i - 1].edge;
        break;
      }
  result.twin.assign(count, kNoTwin);
  for (uint32_t e = 0; e < count; ++e) {
    const uint32_t u = from(e), w = to(e);
    if (w >= top) continue;  // nothing starts at w
    const auto first = out.begin() + start[w], last = out.begin() + start[w + 1];
    const auto it = std::lower_bound(first, last, Out{u, 0});
    if (it != last && it->to == u) result.twin[e] = it->edge;
  }
  return result;
}

}  // namespace quadzip::core
