// Per vertex v with corners c_1..c_d: out(c) = the vertex after v in c's face, in(c) = the one
// before. With every directed edge used once, out() and in() are each injective at v, and
// "c -> the corner whose in() is out(c)" links corners across shared edges. One fan means this
// partial permutation is a single cycle (interior vertex) or a single path (border vertex).
// Linear in the corners for bounded valence; sorting keeps high-valence poles at O(d log d).
#include "geometry/manifold_check.h"

#include <algorithm>
#include <vector>

#include "core/poles.h"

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
    if (d <= core::kPoleEntries) {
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

// Each pair scans its first vertex's corners, except at a pole (core::kPoleEntries): a wheel
// whose rim is decoded before its spokes lists every spoke at the hub, and a scan per spoke
// was quadratic (40,000 spokes: 3.5 s). A pole's pairs are answered together from its
// corners' next and previous vertices, sorted once.
std::optional<std::string> check_edges(const Topology& t, std::span<const std::pair<uint32_t, uint32_t>> pairs) {
  auto twice = [](uint32_t a, uint32_t b, uint32_t out, uint32_t in) -> std::optional<std::string> {
    if (out > 1) return "edge (" + std::to_string(a + 1) + ", " + std::to_string(b + 1) + ") occurs twice";
    if (in > 1) return "edge (" + std::to_string(b + 1) + ", " + std::to_string(a + 1) + ") occurs twice";
    return std::nullopt;
  };
  std::vector<std::pair<uint32_t, uint32_t>> at_poles;
  for (auto [a, b] : pairs) {
    const auto corners = t.corners_of(a);
    if (corners.size() > core::kPoleEntries) {
      at_poles.emplace_back(a, b);
      continue;
    }
    uint32_t out = 0, in = 0;
    for (uint32_t c : corners) out += t.at(t.next(c)) == b, in += t.at(t.prev(c)) == b;
    if (auto bad = twice(a, b, out, in)) return bad;
  }
  std::sort(at_poles.begin(), at_poles.end());
  std::vector<uint32_t> outs, ins;
  for (size_t i = 0; i < at_poles.size();) {
    const uint32_t a = at_poles[i].first;
    outs.clear(), ins.clear();
    for (uint32_t c : t.corners_of(a)) outs.push_back(t.at(t.next(c))), ins.push_back(t.at(t.prev(c)));
    std::sort(outs.begin(), outs.end());
    std::sort(ins.begin(), ins.end());
    auto count = [](const std::vector<uint32_t>& sorted, uint32_t b) {
      const auto [lo, hi] = std::equal_range(sorted.begin(), sorted.end(), b);
      return uint32_t(hi - lo);
    };
    for (; i < at_poles.size() && at_poles[i].first == a; ++i) {
      const uint32_t b = at_poles[i].second;
      if (auto bad = twice(a, b, count(outs, b), count(ins, b))) return bad;
    }
  }
  return std::nullopt;
}

}  // namespace quadzip::geom
