#include "geometry/traversal.h"

#include <algorithm>
#include <array>
#include <memory>

#include "core/poles.h"

namespace quadzip::geom {

namespace {

constexpr uint32_t kNone = 0xffffffffu;

inline uint32_t next_corner(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
inline uint32_t prev_corner(uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }

}  // namespace

// twin[c]: the corner where the twin of c's half-edge (c -> next(c)) starts, kNone on a
// border. Half-edges are bucketed by their start with their end beside them, so finding a
// twin is one contiguous scan of a few entries; the first pairing of a half-edge stands. (The
// forward decoder knows the twins as it attaches faces and hands them over instead.)
std::vector<uint32_t> find_twins(uint32_t nv, std::span<const uint32_t> corners) {
  const uint32_t nc = uint32_t(corners.size());
  std::vector<uint32_t> start(size_t{nv} + 2, 0);
  for (uint32_t c = 0; c < nc; ++c) ++start[corners[c] + 2];
  for (uint32_t v = 0; v < nv; ++v) start[v + 2] += start[v + 1];
  struct HalfEdge {
    uint32_t end, corner;
  };
  const std::unique_ptr<HalfEdge[]> by_start(new HalfEdge[nc]);  // every entry written below
  for (uint32_t c = 0; c < nc; ++c) by_start[start[corners[c] + 1]++] = {corners[next_corner(c)], c};
  // start[v] .. start[v + 1] is v's bucket now, in corner order. A large one (a pole: a fan
  // of 200,000 triangles took 6 s scanned) is sorted by end, then corner, so the search is a
  // binary one and still meets the half-edges to a given end in corner order.
  constexpr uint32_t kScan = uint32_t(core::kPoleEntries);
  const auto by_end = [](const HalfEdge& x, const HalfEdge& y) { return x.end < y.end; };
  for (uint32_t v = 0; v < nv; ++v)
    if (start[v + 1] - start[v] > kScan)
      std::sort(by_start.get() + start[v], by_start.get() + start[v + 1],
                [](const HalfEdge& x, const HalfEdge& y) { return x.end < y.end || (x.end == y.end && x.corner < y.corner); });
  std::vector<uint32_t> twin(nc, kNone);
  for (uint32_t c = 0; c < nc; ++c) {
    if (twin[c] != kNone) continue;
    const uint32_t a = corners[c], b = corners[next_corner(c)];
    uint32_t i = start[b], end = start[b + 1];  // the twin runs b -> a
    const bool sorted = end - i > kScan;
    if (sorted) i = uint32_t(std::lower_bound(by_start.get() + i, by_start.get() + end, HalfEdge{a, 0}, by_end) - by_start.get());
    for (; i < end && (!sorted || by_start[i].end == a); ++i)
      if (by_start[i].end == a && twin[by_start[i].corner] == kNone) {
        const uint32_t g = by_start[i].corner;
        twin[c] = g, twin[g] = c;
        break;
      }
  }
  return twin;
}

std::vector<uint32_t> prediction_degree_order(uint32_t nv, std::span<const uint32_t> corners,
                                              std::span<const uint32_t> twins) {
  const uint32_t nf = uint32_t(corners.size() / 3), nc = uint32_t(corners.size());
  std::vector<uint32_t> found;
  if (twins.size() != corners.size()) found = find_twins(nv, corners), twins = found;
  // The corner across the edge that faces corner c (its far edge next(c) -> prev(c)) is the
  // one before that edge's twin: across c's left edge (c -> next(c)) prev(twin(c)), across its
  // right edge (prev(c) -> c) prev(twin(prev(c))). kNone on a border.
  auto across = [&](uint32_t h) {
    const uint32_t t = twins[h];
    return t < nc ? prev_corner(t) : kNone;
  };
  // Per vertex: kDone once in the order, else its degree so far (saturating at 2: only "more
  // than one" matters). Per face: visited.
  constexpr uint8_t kDone = 0x80;
  std::vector<uint8_t> vertex(nv, 0), face_done(nf, 0);
  std::vector<uint32_t> order;
  order.reserve(nv);
  auto visit = [&](uint32_t v) {
    if (!(vertex[v] & kDone)) vertex[v] = kDone, order.push_back(v);
  };
  auto face_visited = [&](uint32_t c) { return c == kNone || face_done[c / 3]; };
  // Priority 0: the face's far vertex is decoded (nothing to predict); 1: it has two or more
  // decoded triangles; 2: one. Lower goes first; each bucket is a stack.
  auto priority = [&](uint32_t c) {
    uint8_t& s = vertex[corners[c]];
    if (s & kDone) return 0;
    if (s < 2) ++s;
    return s > 1 ? 1 : 2;
  };
  std::array<std::vector<uint32_t>, 3> stacks;
  for (uint32_t f0 = 0; f0 < nf; ++f0) {
    if (face_done[f0]) continue;
    uint32_t c = 3 * f0;
    visit(corners[next_corner(c)]), visit(corners[prev_corner(c)]), visit(corners[c]);
    stacks[0].push_back(c);
    int best = 0;
    for (;;) {
      c = kNone;
      for (int i = best; i < 3 && c == kNone; ++i)
        if (!stacks[size_t(i)].empty()) c = stacks[size_t(i)].back(), stacks[size_t(i)].pop_back(), best = i;
      if (c == kNone) break;
      if (face_done[c / 3]) continue;
      for (;;) {
        face_done[c / 3] = 1;
        visit(corners[c]);
        const uint32_t right = across(prev_corner(c)), left = across(c);
        const bool right_done = face_visited(right), left_done = face_visited(left);
        if (!left_done) {
          const int p = priority(left);
          if (right_done && p <= best) {
            c = left;
            continue;
          }
          stacks[size_t(p)].push_back(left), best = std::min(best, p);
        }
        if (!right_done) {
          const int p = priority(right);
          if (p <= best) {
            c = right;
            continue;
          }
          stacks[size_t(p)].push_back(right), best = std::min(best, p);
        }
        break;
      }
    }
  }
  for (uint32_t v = 0; v < nv; ++v) visit(v);
  return order;
}

bool uses_traversal_order(std::span<const uint32_t> offsets) {
  if (offsets.size() < 2) return false;
  for (size_t f = 0; f + 1 < offsets.size(); ++f)
    if (offsets[f + 1] - offsets[f] != 3) return false;
  return true;
}

void positions_to_order(std::span<const float> in, std::span<const uint32_t> order, std::vector<float>& out) {
  out.resize(3 * order.size());
  for (size_t i = 0; i < order.size(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + size_t(k)] = in[3 * size_t{order[i]} + size_t(k)];
}

void positions_from_order(std::span<const float> in, std::span<const uint32_t> order, std::vector<float>& out) {
  out.resize(3 * order.size());
  for (size_t i = 0; i < order.size(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * size_t{order[i]} + size_t(k)] = in[3 * i + size_t(k)];
}

}  // namespace quadzip::geom
