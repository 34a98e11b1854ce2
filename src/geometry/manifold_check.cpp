// Per vertex v with corners c_1..c_d: out(c) = the vertex after v in c's face, in(c) = the one
// before. With every directed edge used once, out() and in() are each injective at v, and
// "c -> the corner whose in() is out(c)" links corners across shared edges. One fan means this
// partial permutation is a single cycle (interior vertex) or a single path (border vertex).
// Linear in the corners for bounded valence; sorting keeps high-valence poles at O(d log d).
#include "geometry/manifold_check.h"

#include <algorithm>
#include <vector>

namespace quadzip::geom {

std::optional<std::string> check_manifold(const Topology& t) {
  {
    // Distinct vertices in every face.
    std::vector<uint32_t> stamp(t.referenced_count(), UINT32_MAX);
    for (uint32_t f = 0; f < t.face_count(); ++f)
      for (uint32_t c = t.face_begin(f); c < t.face_end(f); ++c) {
        if (stamp[t.at(c)] == f) return "face " + std::to_string(f + 1) + " repeats a vertex";
        stamp[t.at(c)] = f;
      }
  }
  std::vector<uint32_t> outs, ins, succ;
  std::vector<std::pair<uint32_t, uint32_t>> by_in;
  std::vector<uint8_t> has_pred;
  for (uint32_t v = 0; v < t.referenced_count(); ++v) {
    const auto corners = t.corners_of(v);
    const size_t d = corners.size();
    if (d == 0) continue;
    outs.resize(d), ins.resize(d), has_pred.assign(d, 0);
    for (size_t i = 0; i < d; ++i) {
      const uint32_t c = corners[i];
      outs[i] = t.at(t.next(c));
      ins[i] = t.at(t.prev(c));
    }
    size_t ends = 0;
    succ.assign(d, UINT32_MAX);
    if (d <= 16) {
      // Typical valences: quadratic scans beat sorting.
      for (size_t i = 0; i < d; ++i)
        for (size_t j = i + 1; j < d; ++j) {
          if (ins[i] == ins[j])
            return "edge (" + std::to_string(ins[i] + 1) + ", " + std::to_string(v + 1) + ") occurs twice";
          if (outs[i] == outs[j])
            return "edge (" + std::to_string(v + 1) + ", " + std::to_string(outs[i] + 1) + ") occurs twice";
        }
      for (size_t i = 0; i < d; ++i) {
        size_t j = 0;
        while (j < d && ins[j] != outs[i]) ++j;
        if (j < d) succ[i] = uint32_t(j), has_pred[j] = 1;
        else ++ends;
      }
    } else {
      by_in.resize(d);
      for (size_t i = 0; i < d; ++i) by_in[i] = {ins[i], uint32_t(i)};
      std::sort(by_in.begin(), by_in.end());
      for (size_t i = 1; i < d; ++i)
        if (by_in[i].first == by_in[i - 1].first)
          return "edge (" + std::to_string(by_in[i].first + 1) + ", " + std::to_string(v + 1) + ") occurs twice";
      std::vector<uint32_t> sorted_outs(outs.begin(), outs.end());
      std::sort(sorted_outs.begin(), sorted_outs.end());
      for (size_t i = 1; i < d; ++i)
        if (sorted_outs[i] == sorted_outs[i - 1])
          return "edge (" + std::to_string(v + 1) + ", " + std::to_string(sorted_outs[i] + 1) + ") occurs twice";
      for (size_t i = 0; i < d; ++i) {
        auto it = std::lower_bound(by_in.begin(), by_in.end(), std::make_pair(outs[i], uint32_t(0)));
        if (it != by_in.end() && it->first == outs[i]) succ[i] = it->second, has_pred[it->second] = 1;
        else ++ends;
      }
    }
    if (ends > 1) return "vertex " + std::to_string(v + 1) + " has several fans";
    size_t start = 0;
    if (ends == 1)
      while (start < d && has_pred[start]) ++start;  // the path's first corner
    size_t steps = 1;
    for (size_t i = succ[start]; i != UINT32_MAX && i != start && steps <= d; i = succ[i]) ++steps;
    if (steps != d) return "vertex " + std::to_string(v + 1) + " has several fans";
  }
  return std::nullopt;
}

std::optional<std::string> check_edges(const Topology& t, std::span<const std::pair<uint32_t, uint32_t>> pairs) {
  for (auto [a, b] : pairs) {
    uint32_t out = 0, in = 0;
    for (uint32_t c : t.corners_of(a)) out += t.at(t.next(c)) == b, in += t.at(t.prev(c)) == b;
    if (out > 1) return "edge (" + std::to_string(a + 1) + ", " + std::to_string(b + 1) + ") occurs twice";
    if (in > 1) return "edge (" + std::to_string(b + 1) + ", " + std::to_string(a + 1) + ") occurs twice";
  }
  return std::nullopt;
}

}  // namespace quadzip::geom
