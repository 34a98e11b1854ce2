// The geometry coder's corner lists (topology.h): one CSR array over vertex ids, filled in face
// order. The start array doubles as the fill cursor (counts one slot ahead, shifted back by the
// fill itself), so building needs no second per-vertex array.
#include "geometry/topology.h"

#include <algorithm>

namespace quadzip::geom {

namespace {

constexpr uint32_t kNone = UINT32_MAX;
inline void set_bit(std::vector<uint64_t>& bits, uint32_t v) { bits[v >> 6] |= uint64_t{1} << (v & 63); }
inline bool bit(const std::vector<uint64_t>& bits, uint32_t v) { return (bits[v >> 6] >> (v & 63)) & 1; }

// A fallback vertex's across-gate question (predict.h): r at corner c of its first face, a quad
// whose gate is w0 -> w1; gate: the answer, the corner at w1 of the face containing w1 -> w0.
struct GateQuestion {
  uint32_t r, c, w0, w1, gate = kNone;
};

}  // namespace

Topology::Topology(uint32_t vertex_count, std::span<const uint32_t> corners, std::span<const uint32_t> offsets,
                   CornerLists lists, std::span<const uint32_t> complete_too)
    : corners_(corners), offsets_(offsets), quads_(offsets.empty()), nv_(vertex_count) {
  if (!quads_) {
    face_of_.resize(corners.size());
    for (uint32_t f = 0; f + 1 < offsets.size(); ++f)
      for (uint32_t c = offsets[f]; c < offsets[f + 1]; ++c) face_of_[c] = f;
  }
  // Sized by the vertices the faces reference, not by the declared count: a forged stream's
  // vertex count is not backed by data (vertices past the last referenced one are isolated).
  uint32_t referenced = 0;
  for (uint32_t v : corners) referenced = v + 1 > referenced ? v + 1 : referenced;
  const uint32_t faces = face_count();

  // The corner of quad f at its only largest vertex id, if it has one.
  auto top_corner = [&](uint32_t f) {
    const uint32_t b = face_begin(f);
    if (face_end(f) - b != 4) return kNone;
    uint32_t best = b;
    for (uint32_t c = b + 1; c < b + 4; ++c)
      if (corners[c] > corners[best]) best = c;
    for (uint32_t c = b; c < b + 4; ++c)
      if (c != best && corners[c] == corners[best]) return kNone;
    return best;
  };
  // CSR lists of the corners `listed(c, top)` accepts (top: the face's top_corner(), when
  // `tops`), in face order; `extra(append)` may then append more per vertex if `extras(count)`
  // counted them first. start_[v + 2] counts v's entries; then start_[v + 1] is v's fill
  // cursor, and once filled holds v's end, which is v + 1's start.
  auto build = [&](bool tops, auto&& listed, auto&& extras, auto&& extra) {
    start_.assign(size_t{referenced} + 2, 0);
    auto each_listed = [&](auto&& visit) {
      for (uint32_t f = 0; f < faces; ++f) {
        const uint32_t top = tops ? top_corner(f) : kNone;
        for (uint32_t c = face_begin(f), e = face_end(f); c < e; ++c)
          if (listed(c, top)) visit(corners[c], c);
      }
    };
    each_listed([&](uint32_t v, uint32_t) { ++start_[size_t{v} + 2]; });
    extras([&](uint32_t v) { ++start_[size_t{v} + 2]; });
    for (size_t i = 2; i < start_.size(); ++i) start_[i] += start_[i - 1];
    at_vertex_.assign(start_.back(), 0);
    auto append = [&](uint32_t v, uint32_t entry) { at_vertex_[start_[size_t{v} + 1]++] = entry; };
    each_listed(append);
    extra(append);
    start_.pop_back();
  };
  auto none = [](auto&&) {};
  if (lists == CornerLists::kAll) {
    build(false, [](uint32_t, uint32_t) { return true; }, none, none);
    return;
  }

  const size_t words = (size_t{referenced} + 63) / 64;
  std::vector<uint64_t> seen(words, 0);  // first: predicted by a parallelogram
  for (uint32_t f = 0; f < faces; ++f)
    if (const uint32_t c = top_corner(f); c != kNone) set_bit(seen, corners[c]);
  complete_.assign(words, 0), gated_.assign(words, 0);
  // Every other vertex falls back on its first face: across the gate where it can, else on
  // its decoded neighbours (every corner).
  std::vector<GateQuestion> questions;
  for (uint32_t f = 0; f < faces; ++f) {
    const uint32_t b = face_begin(f), e = face_end(f);
    for (uint32_t c = b; c < e; ++c) {
      const uint32_t v = corners[c];
      if (bit(seen, v)) continue;
      set_bit(seen, v);  // now: handled at its first corner
      if (e - b == 4 && c - b >= 2 && corners[b] < v && corners[b + 1] < v)
        questions.push_back({v, c, corners[b], corners[b + 1]});
      else
        set_bit(complete_, v);
    }
  }
  // The answers, from temporary complete lists of the gates' second vertices: each list is
  // read once (a pole may be the w1 of many questions), against its questions sorted by w0.
  {
    std::vector<uint64_t> asked(words, 0);
    for (const GateQuestion& q : questions) set_bit(asked, q.w1);
    build(false, [&](uint32_t c, uint32_t) { return bit(asked, corners[c]); }, none, none);
    auto by_edge = [](const GateQuestion& a, const GateQuestion& b) { return a.w1 != b.w1 ? a.w1 < b.w1 : a.w0 < b.w0; };
    std::sort(questions.begin(), questions.end(), by_edge);
    for (size_t i = 0; i < questions.size();) {
      const uint32_t w1 = questions[i].w1;
      size_t end = i;
      while (end < questions.size() && questions[end].w1 == w1) ++end;
      for (uint32_t gc : corners_of(w1)) {  // in face order: the first face with w1 -> w0 answers
        GateQuestion key{0, 0, corners[next(gc)], w1};
        for (auto q = std::lower_bound(questions.begin() + i, questions.begin() + end, key, by_edge);
             q != questions.begin() + end && q->w0 == key.w0; ++q)
          if (q->gate == kNone) q->gate = gc;
      }
      i = end;
    }
    // The prediction needs g2 or g3 of G = (w1, w0, g2, g3, ...) decoded; else it falls through.
    for (GateQuestion& q : questions) {
      if (q.gate == kNone) continue;
      const uint32_t after_w0 = next(next(q.gate));
      const uint32_t g2 = corners[after_w0], g3 = corners[next(after_w0)];
      if (!(g2 < q.r || (degree(q.gate) == 4 && g3 < q.r))) q.gate = kNone;
    }
  }
  for (const GateQuestion& q : questions) set_bit(q.gate == kNone ? complete_ : gated_, q.r);
  for (uint32_t v : complete_too)
    if (v < referenced) set_bit(complete_, v);
  // Parallelogram corners of incomplete vertices, every corner of complete ones, then for a
  // gated vertex its first corner (unless complete) and the gate corner.
  build(
      true, [&](uint32_t c, uint32_t top) { return c == top || bit(complete_, corners[c]); },
      [&](auto&& count) {
        for (const GateQuestion& q : questions)
          if (q.gate != kNone) {
            if (!bit(complete_, q.r)) count(q.r);
            count(q.r);
          }
      },
      [&](auto&& append) {
        for (const GateQuestion& q : questions)
          if (q.gate != kNone) {
            if (!bit(complete_, q.r)) append(q.r, q.c);
            append(q.r, q.gate);
          }
      });
}

}  // namespace quadzip::geom
