// The geometry coder's corner lists (topology.h): one CSR array over vertex ids, filled in face
// order. The start array doubles as the fill cursor (counts one slot ahead, shifted back by the
// fill itself), so building needs no second per-vertex array.
#include "geometry/topology.h"

#include <algorithm>
#include <bit>

namespace quadzip::geom {

namespace {

inline void set_bit(std::vector<uint64_t>& bits, uint32_t v) { bits[v >> 6] |= uint64_t{1} << (v & 63); }

}  // namespace

Topology::Topology(uint32_t vertex_count, std::span<const uint32_t> corners, std::span<const uint32_t> offsets,
                   CornerLists lists, std::span<const uint32_t> complete_too)
    : corners_(corners), offsets_(offsets), quads_(offsets.empty()), nv_(vertex_count) {
  if (!quads_) {
    triangles_ = corners.size() % 3 == 0 && offsets.size() == corners.size() / 3 + 1;
    for (uint32_t f = 0; triangles_ && f < offsets.size(); ++f) triangles_ = offsets[f] == 3 * f;
  }
  if (!quads_ && !triangles_) {
    face_of_.resize(corners.size());
    for (uint32_t f = 0; f + 1 < offsets.size(); ++f)
      for (uint32_t c = offsets[f]; c < offsets[f + 1]; ++c) face_of_[c] = f;
  }
  // Sized by the vertices the faces reference, not by the declared count: a forged stream's
  // vertex count is not backed by data (vertices past the last referenced one are isolated).
  uint32_t largest = 0;
  for (uint32_t v : corners) largest = std::max(largest, v);
  const uint32_t referenced = corners.empty() ? 0 : largest + 1;
  const uint32_t faces = face_count();

  // Every pass visits the corners in order as visit(c, f, pos, deg): c at position pos of face
  // f of degree deg; written once, compiled apart for pure quads (c / 4, c % 4, 4).
  auto each_corner = [&](auto&& visit) {
    const uint32_t n = uint32_t(corners.size());
    if (quads_) {
      for (uint32_t c = 0; c < n; ++c) visit(c, c >> 2, c & 3u, 4u);
    } else if (triangles_) {
      for (uint32_t c = 0, f = 0; c < n; c += 3, ++f) visit(c, f, 0u, 3u), visit(c + 1, f, 1u, 3u), visit(c + 2, f, 2u, 3u);
    } else {
      for (uint32_t c = 0; c < n; ++c) {
        const uint32_t f = face_of_[c], b = offsets_[f];
        visit(c, f, c - b, offsets_[f + 1] - b);
      }
    }
  };
  start_.assign(size_t{referenced} + 2, 0);  // start_[v + 2]: how many entries v's list gets
  // Fills the lists from the counts: start_[v + 1] becomes v's fill cursor, and once filled
  // holds v's end, which is v + 1's start. `listed(c, f, pos)` (0 or 1) picks corners in face
  // order, branch-free (which ones is random): an unlisted corner is stored to a scratch slot
  // past the end and its cursor stays. `extra(append)` then appends what the counts also hold.
  auto fill = [&](auto&& listed, auto&& extra) {
    for (size_t i = 2; i < start_.size(); ++i) start_[i] += start_[i - 1];
    const uint32_t total = start_.back();
    at_vertex_.assign(size_t{total} + 1, 0);
    each_corner([&](uint32_t c, uint32_t f, uint32_t pos, uint32_t) {
      const uint32_t l = listed(c, f, pos);
      uint32_t& cursor = start_[size_t{corners[c]} + 1];
      at_vertex_[total + ((cursor - total) & (0u - l))] = c;
      cursor += l;
    });
    extra([&](uint32_t v, uint32_t entry) { at_vertex_[start_[size_t{v} + 1]++] = entry; });
    at_vertex_.pop_back();
    start_.pop_back();
  };
  if (lists == CornerLists::kAll) {
    for (uint32_t v : corners) ++start_[size_t{v} + 2];
    fill([](uint32_t, uint32_t, uint32_t) { return 1u; }, [](auto&&) {});
    index_poles();
    return;
  }

  // Per vertex while building: kTop, the only largest id of some quad (predicted by its
  // parallelograms, which are listed); kSeen, its first corner passed; kComplete, every corner
  // listed; kPending, an across-gate question asked (its corners counted in case it fails).
  enum : uint8_t { kTop = 1, kSeen = 2, kComplete = 4, kPending = 8 };
  std::vector<uint8_t> state(referenced, 0);
  for (uint32_t v : complete_too)
    if (v < referenced) state[v] |= kComplete;
  // The triangle and polygon predictions (predict.h) read every corner of r and, across a
  // triangle's far edge, of its corners: a vertex of any face but a quad lists all.
  if (!quads_)
    for (uint32_t f = 0; f < faces; ++f)
      if (face_end(f) - face_begin(f) != 4)
        for (uint32_t c = face_begin(f); c < face_end(f); ++c) state[corners[c]] |= kComplete;
  // A triangle's parallelogram looks across its far edge (predict.h): its vertices list all.
  if (!quads_)
    for (uint32_t f = 0; f < faces; ++f)
      if (face_end(f) - face_begin(f) == 3)
        for (uint32_t c = face_begin(f); c < face_end(f); ++c) state[corners[c]] |= kComplete;
  // Per face, the position of the corner at its only largest vertex id if it is a quad and
  // has one (its top), else -1, which no position equals. Branch-free: which corner is
  // largest is random.
  std::vector<int8_t> top(faces);
  for (uint32_t f = 0; f < faces; ++f) {
    const uint32_t b = face_begin(f);
    int8_t t = -1;
    if (face_end(f) - b == 4) {
      const uint32_t* q = corners.data() + b;
      const uint32_t m = std::max(std::max(q[0], q[1]), std::max(q[2], q[3]));
      const unsigned eq = unsigned(q[0] == m) | unsigned(q[1] == m) << 1 | unsigned(q[2] == m) << 2 | unsigned(q[3] == m) << 3;
      if ((eq & (eq - 1)) == 0) {  // one bit (eq > 0); has_single_bit is a libgcc call without -mpopcnt
        t = int8_t(std::countr_zero(eq));
        state[m] |= kTop;
        start_[size_t{m} + 2] += (state[m] & kComplete) == 0;
      }
    }
    top[f] = t;
  }
  // Every other vertex falls back on its first face: across the gate where it can, else on
  // its decoded neighbours (every corner).
  std::vector<GateQuestion> questions;
  each_corner([&](uint32_t c, uint32_t, uint32_t pos, uint32_t deg) {
    const uint32_t v = corners[c];
    uint8_t st = state[v];
    if (!(st & (kTop | kSeen))) [[unlikely]] {  // v's first corner, v without a parallelogram
      const uint32_t b = c - pos;
      st |= kSeen;
      if (deg == 4 && pos >= 2 && corners[b] < v && corners[b + 1] < v) {
        questions.push_back({v, c, corners[b], corners[b + 1]});
        st |= kPending;
      } else {
        st |= kComplete;
      }
      state[v] = st;
    }
    start_[size_t{v} + 2] += (st & (kComplete | kPending)) != 0;
  });
  answer_gate_questions(questions, referenced);
  // An answered vertex keeps its first corner (unless complete) and the gate corner; an
  // unanswered one all its corners, as counted.
  for (const GateQuestion& q : questions) {
    uint8_t& st = state[q.r];
    if (q.gate == kNoGate) st |= kComplete;
    else if (!(st & kComplete)) start_[size_t{q.r} + 2] = 2;
    else ++start_[size_t{q.r} + 2];
  }
  fill(
      [&](uint32_t c, uint32_t f, uint32_t pos) {
        const uint32_t complete = (state[corners[c]] & kComplete) != 0;
        return complete | (uint32_t(pos == uint32_t(int32_t{top[f]})) & (complete ^ 1u));
      },
      [&](auto&& append) {
        for (const GateQuestion& q : questions)
          if (q.gate != kNoGate) {
            if (!(state[q.r] & kComplete)) append(q.r, q.c);
            append(q.r, q.gate);
          }
      });
  const size_t words = (size_t{referenced} + 63) / 64;
  complete_.assign(words, 0), gated_.assign(words, 0);
  for (uint32_t v = 0; v < referenced; ++v)
    if (state[v] & kComplete) set_bit(complete_, v);
  for (const GateQuestion& q : questions)
    if (q.gate != kNoGate) set_bit(gated_, q.r);
  index_poles();
}

void Topology::index_poles() {
  pole_start_.assign(1, 0);
  for (uint32_t v = 0; v < referenced_count(); ++v) {
    const std::span<const uint32_t> list = corners_of(v);
    if (list.size() <= core::kPoleEntries) continue;
    poles_.push_back(v);
    const size_t first = pole_edges_.size();
    for (uint32_t i = 0; i < list.size(); ++i) pole_edges_.push_back(uint64_t{at(next(list[i]))} << 32 | i);
    std::sort(pole_edges_.begin() + long(first), pole_edges_.end());  // by next vertex, then place
    pole_start_.push_back(uint32_t(pole_edges_.size()));
  }
}

bool Topology::find_edge_at_pole(uint32_t a, uint32_t b, uint32_t& corner) const {
  const size_t i = size_t(std::lower_bound(poles_.begin(), poles_.end(), a) - poles_.begin());
  const auto first = pole_edges_.begin() + pole_start_[i], last = pole_edges_.begin() + pole_start_[i + 1];
  const auto edge = std::lower_bound(first, last, uint64_t{b} << 32);
  if (edge == last || (*edge >> 32) != b) return false;
  return corner = corners_of(a)[uint32_t(*edge)], true;
}

// The first corner, in face order, of an edge w1 -> w0 for each question, in one pass over the
// corners against the questions grouped by w1 (a counting sort: the groups' offsets are read in
// about the corners' own order, unlike a hash); a large group (a forged pole) is sorted by w0 and
// searched. Then the prediction needs g2, or g3 of a quad, of G = (w1, w0, g2, g3, ...)
// decoded; else it falls through (no answer).
void Topology::answer_gate_questions(std::vector<GateQuestion>& questions, uint32_t referenced) const {
  if (questions.empty()) return;
  constexpr uint32_t kScan = 8;  // groups up to this size are scanned
  std::vector<uint32_t> group(size_t{referenced} + 2, 0);
  for (const GateQuestion& q : questions) ++group[size_t{q.w1} + 2];
  for (size_t i = 2; i < group.size(); ++i) group[i] += group[i - 1];
  {
    std::vector<GateQuestion> by_w1(questions.size());
    for (const GateQuestion& q : questions) by_w1[group[size_t{q.w1} + 1]++] = q;
    questions.swap(by_w1);
  }
  // group[v] .. group[v + 1]: v's questions.
  auto by_w0 = [](const GateQuestion& a, const GateQuestion& b) { return a.w0 < b.w0; };
  for (uint32_t v = 0; v < referenced; ++v)
    if (group[v + 1] - group[v] > kScan)
      std::sort(questions.begin() + group[v], questions.begin() + group[v + 1], by_w0);
  for (uint32_t c = 0; c < corners_.size(); ++c) {
    const uint32_t v = corners_[c], first = group[v], last = group[size_t{v} + 1];
    if (first == last) continue;
    const uint32_t w0 = corners_[next(c)];
    auto q = questions.begin() + first, end = questions.begin() + last;
    if (last - first <= kScan) {
      for (; q != end; ++q)
        if (q->w0 == w0 && q->gate == kNoGate) q->gate = c;
    } else {
      // The run of questions with this w0 is answered all at once, so a repeat costs a search.
      q = std::lower_bound(q, end, GateQuestion{0, 0, w0, v}, by_w0);
      if (q == end || q->w0 != w0 || q->gate != kNoGate) continue;
      for (; q != end && q->w0 == w0; ++q) q->gate = c;
    }
  }
  for (GateQuestion& q : questions) {
    if (q.gate == kNoGate) continue;
    const uint32_t after_w0 = next(next(q.gate));
    const uint32_t g2 = corners_[after_w0], g3 = corners_[next(after_w0)];
    if (!(g2 < q.r || (degree(q.gate) == 4 && g3 < q.r))) q.gate = kNoGate;
  }
}

}  // namespace quadzip::geom
