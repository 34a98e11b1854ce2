// Mirror copies (format 6; design/geometry.md, "mirror-copy mode"): on a mirror-symmetric model
// (spot: 46 % of the vertices at 14 bits) many a vertex is the exact reflection, about a plane
// normal to one axis, of a vertex already decoded. Such a vertex is coded as a flag and a small
// index instead of a residual: its partner is found through the topology, as a neighbour of the
// partner of a decoded neighbour (reflection maps edges to edges), so no global index is spent.
// Integer domains only (quantized and decimal grids), where "exact" is exact.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "geometry/topology.h"

namespace quadzip::geom {

// The reflection v[axis] -> sum - v[axis]; axis < 0: off.
struct Mirror {
  int axis = -1;
  int64_t sum = 0;
};

class MirrorIndex {
 public:
  static constexpr uint32_t kNone = 0xffffffffu;
  // Work per vertex is bounded (a forged topology may have huge valences): at most kCorners
  // corners of a vertex and of each partner are looked at, and at most kCandidates kept.
  static constexpr uint32_t kCorners = 16, kCandidates = 32;

  explicit MirrorIndex(Mirror m) : m_(m), slots_(64, kNone) {}

  // Records decoded vertex r (positions v, 3 per vertex; r's are set): the first vertex at a
  // position owns it; r is linked with the owner at its reflection (two hash probes per vertex,
  // so that candidates() reads partners from arrays).
  void add(const int64_t* v, uint32_t r) {
    if (partner_.size() <= r) partner_.resize(size_t{r} + 1, kNone), owner_.resize(size_t{r} + 1, kNone);
    if (2 * (count_ + 1) > slots_.size()) grow(v);
    const uint32_t owner = insert(v, r);
    owner_[r] = owner;
    if (owner != r) return;  // a repeated position shares its owner's partner
    int64_t q[3];
    reflect(v + 3 * size_t{r}, q);
    const uint32_t m = find(v, q);  // r itself when r lies on the plane
    if (m == kNone) return;
    partner_[r] = m;
    partner_[m] = r;  // r is the first vertex at m's reflection
  }

  // The decoded vertex at the reflection of p (the position of a vertex not yet added), or kNone.
  uint32_t mirror_of(const int64_t* v, const int64_t* p) const {
    int64_t q[3];
    reflect(p, q);
    return find(v, q);
  }

  // Candidate partners of vertex r: the decoded neighbours, in a fixed order without repeats,
  // of the partner of r's first decoded neighbour (in corner order) whose partner has any.
  // One neighbourhood holds the true partner wherever the connectivity is symmetric too, in
  // fewer candidates: spot 4,662 B instead of 4,712 with every neighbour's partner, beast
  // 44,819 instead of 45,027 (a shuffled synthetic plate loses: 966 instead of 894 B, since
  // the count, the flag's context, says less there); decoding is about 4 % faster.
  const std::vector<uint32_t>& candidates(const Topology& t, uint32_t r) {
    out_.clear();
    const auto corners = t.corners_of(r);
    for (uint32_t i = 0; i < corners.size() && i < kCorners; ++i) {
      for (uint32_t nb : {t.at(t.next(corners[i])), t.at(t.prev(corners[i]))}) {
        if (nb >= r) continue;
        const uint32_t pn = partner_[owner_[nb]];
        if (pn == kNone) continue;
        const auto pc = t.corners_of(pn);
        for (uint32_t j = 0; j < pc.size() && j < kCorners; ++j) {
          for (uint32_t m : {t.at(t.next(pc[j])), t.at(t.prev(pc[j]))}) {
            if (m >= r || std::find(out_.begin(), out_.end(), m) != out_.end()) continue;
            out_.push_back(m);
            if (out_.size() == kCandidates) return out_;
          }
        }
        if (!out_.empty()) return out_;  // one partner's neighbourhood suffices
      }
    }
    return out_;
  }

  void reflect(const int64_t* from, int64_t* to) const {
    for (int k = 0; k < 3; ++k) to[k] = from[k];
    to[m_.axis] = m_.sum - from[m_.axis];
  }

 private:
  // Open addressing over vertex ids, compared by their positions (linear probing).
  static uint64_t hash(const int64_t* p) {
    uint64_t h = uint64_t(p[0]) * 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 31) ^ uint64_t(p[1])) * 0xC2B2AE3D27D4EB4Full;
    h = (h ^ (h >> 29) ^ uint64_t(p[2])) * 0x165667B19E3779F9ull;
    return h ^ (h >> 32);
  }
  // The slot holding position p, or the empty slot where it would go (linear probing).
  size_t slot_of(const int64_t* v, const int64_t* p) const {
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash(p) & mask;; i = (i + 1) & mask) {
      const uint32_t id = slots_[i];
      if (id == kNone) return i;
      const int64_t* x = v + 3 * size_t{id};
      if (x[0] == p[0] && x[1] == p[1] && x[2] == p[2]) return i;
    }
  }
  uint32_t find(const int64_t* v, const int64_t* p) const { return slots_[slot_of(v, p)]; }
  // Inserts r unless its position is taken; returns the position's owner.
  uint32_t insert(const int64_t* v, uint32_t r) {
    uint32_t& id = slots_[slot_of(v, v + 3 * size_t{r})];
    if (id == kNone) id = r, ++count_;
    return id;
  }
  void grow(const int64_t* v) {
    std::vector<uint32_t> old(2 * slots_.size(), kNone);
    old.swap(slots_);
    count_ = 0;
    for (uint32_t id : old)
      if (id != kNone) insert(v, id);
  }

  Mirror m_;
  std::vector<uint32_t> slots_, partner_, owner_;
  size_t count_ = 0;
  std::vector<uint32_t> out_;
};

// The encoder's choice: the bounding-box mid-plane of the axis with the most vertices whose
// reflection is another vertex, if that is at least a tenth of them (judged on a sample of at
// most 4096 vertices against all of them, so that the test stays cheap at scale).
inline Mirror find_mirror(const std::vector<int64_t>& v) {
  using Key = std::array<int64_t, 3>;
  const size_t n = v.size() / 3;
  Mirror best;
  if (n < 16) return best;
  std::vector<Key> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  std::sort(keys.begin(), keys.end());
  const size_t stride = std::max<size_t>(1, n / 4096);
  size_t samples = 0;
  for (size_t i = 0; i < n; i += stride) ++samples;
  size_t best_count = samples / 10;
  for (int a = 0; a < 3; ++a) {
    int64_t lo = v[a], hi = v[a];
    for (size_t i = 0; i < n; ++i) lo = std::min(lo, v[3 * i + a]), hi = std::max(hi, v[3 * i + a]);
    size_t count = 0;
    for (size_t i = 0; i < n; i += stride) {
      Key k{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
      if (2 * k[a] == lo + hi) continue;  // on the plane: its own reflection
      k[a] = lo + hi - k[a];
      count += std::binary_search(keys.begin(), keys.end(), k);
    }
    if (count > best_count) best_count = count, best = {a, lo + hi};
  }
  return best;
}

}  // namespace quadzip::geom
