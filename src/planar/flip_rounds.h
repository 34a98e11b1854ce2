// The flip stream (design/delaunay2d.md section 6, ROUNDS): starting from the constrained
// Delaunay triangulation, the decoder replays the encoder's Lawson flips backwards in rounds of
// independent flips. In each round it lists candidate edges in a canonical order (by their
// vertex pair), skips those no flip of the round can be, and reads one adaptive bit per
// remaining candidate. One template runs on both sides: the encoder's oracle answers the bits.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "entropy/coder_io.h"
#include "planar/tri_table.h"

namespace quadzip::planar {

struct RoundModels {
  entropy::AdaptiveBit bit[16];  // (first round or not) x cotangent bucket
};

struct RoundStats {
  uint32_t rounds = 0;
};

inline uint64_t edge_key(uint32_t a, uint32_t b) {
  return a < b ? (uint64_t{a} << 32) | b : (uint64_t{b} << 32) | a;
}

// Applies `flips` flips to t. oracle(u, v, round) answers the encoder's bits (ignored when
// decoding). Returns false if the stream is corrupt (a round without a flip) or the coder failed.
template <class Io, class Oracle>
bool code_rounds(Io& io, TriTable& t, const std::vector<Point>& p, uint64_t flips, Oracle&& oracle,
                 RoundStats* stats) {
  RoundModels models;
  std::vector<uint32_t> stamp(t.triangle_count(), 0);
  std::vector<std::pair<uint64_t, uint32_t>> cand;  // (vertex pair key, corner facing it)
  std::vector<uint32_t> marked, touched;
  cand.reserve(t.v.size() / 2);
  for (uint32_t c = 0; c < t.v.size(); ++c)
    if (t.o[c] != kNoCorner && c < t.o[c]) cand.emplace_back(edge_key(t.v[next_corner(c)], t.v[prev_corner(c)]), c);
  uint64_t done = 0;
  for (uint32_t round = 1; done < flips; ++round) {
    std::sort(cand.begin(), cand.end());
    marked.clear();
    const uint32_t ctx_base = round == 1 ? 0 : 8;
    for (const auto& [key, c] : cand) {
      if (done + marked.size() == flips) break;
      const uint32_t d = t.o[c];
      if (d == kNoCorner || stamp[c / 3] == round || stamp[d / 3] == round) continue;
      const uint32_t a = t.v[next_corner(c)], b = t.v[prev_corner(c)], cv = t.v[c], dv = t.v[d];
      const Point &pa = p[a], &pb = p[b], &pc = p[cv], &pd = p[dv];
      if (!flippable(pa, pb, pc, pd) || illegal(pa, pb, pc, pd)) continue;
      const bool want = Io::kEncoding ? oracle(a, b, round) : false;
      if (io.bit(models.bit[ctx_base + cotangent_bucket(pa, pb, pc, pd)], want)) {
        marked.push_back(c);
        stamp[c / 3] = stamp[d / 3] = round;
      }
    }
    if (stats) stats->rounds = round;
    if (marked.empty()) return false;
    touched.clear();
    for (uint32_t c : marked) {
      const uint32_t d = t.o[c];
      t.flip(c);
      touched.insert(touched.end(), {c, d, prev_corner(c), prev_corner(d)});
    }
    done += marked.size();
    // Next candidates: the four outer edges of every flipped quad, each once.
    cand.clear();
    for (uint32_t c : touched) {
      const uint32_t d = t.o[c];
      if (d != kNoCorner) cand.emplace_back(0, std::min(c, d));
    }
    std::sort(cand.begin(), cand.end(), [](const auto& l, const auto& r) { return l.second < r.second; });
    cand.erase(std::unique(cand.begin(), cand.end(), [](const auto& l, const auto& r) { return l.second == r.second; }),
               cand.end());
    for (auto& [key, c] : cand) key = edge_key(t.v[next_corner(c)], t.v[prev_corner(c)]);
  }
  return true;
}

}  // namespace quadzip::planar
