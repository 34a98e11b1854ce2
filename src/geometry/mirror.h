// Mirror copies (format 6; design/geometry.md, "mirror-copy mode"): on a mirror-symmetric model
// (spot: 46 % of the vertices at 14 bits) many a vertex is the exact reflection, about a plane
// normal to one axis, of a vertex already decoded. Such a vertex is coded as a flag and a small
// index instead of a residual: its partner is found through the topology, as a neighbour of the
// partner of a decoded neighbour (reflection maps edges to edges), so no global index is spent.
// Integer domains only (quantized and decimal grids), where "exact" is exact.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <vector>

#include "core/parallel.h"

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

  // vertices: how many are expected (the arrays are sized for them; more may come).
  // The table is sized once for them at a load of at most 3/4 (no rehash, no second table).
  MirrorIndex(Mirror m, size_t vertices) : m_(m) {
    size_t n = 64;
    while (3 * n < 4 * vertices + 4) n *= 2;
    slots_.assign(n, kNone);
    partner_.assign(vertices, kNone);
    set_id_bits(vertices);
  }

  // Positions `v` are read as v[3 * vertex + axis] (a pointer or a position_store.h view).
  // Records decoded vertex r (r's position is set; vertices come in increasing order): the
  // first vertex at a position owns it; r is linked with the owner at its reflection (two hash
  // probes per vertex, so that candidates() reads partners from arrays).
  template <class V>
  void add(const V& v, uint32_t r) {
    if (partner_.size() <= r) {  // more than expected: grow by doubling
      const size_t n = std::max<size_t>(size_t{r} + 1, 2 * partner_.size());
      partner_.resize(n, kNone);
    }
    if (r >= max_id_ || 4 * (count_ + 1) > 3 * slots_.size()) grow(v, r);
    const int64_t p[3] = {v[3 * size_t{r}], v[3 * size_t{r} + 1], v[3 * size_t{r} + 2]};
    int64_t q[3];
    reflect(v, r, q);
    // Both probes start with a cache miss in a table far larger than the cache: ask for the
    // second line before walking the first.
    const uint64_t hp = hash(p), hq = hash(q);
    __builtin_prefetch(&slots_[hq & (slots_.size() - 1)]);
    const size_t at = slot_of(v, p, hp);
    if (slots_[at] == kNone) slots_[at] = tagged(r, hp), ++count_;
    const uint32_t owner = slots_[at] & id_mask_;
    if (owner != r) {  // a repeated position shares its owner's partner
      partner_[r] = kRepeat;
      repeats_.emplace_back(r, owner);
      return;
    }
    const uint32_t m = id_at(slot_of(v, q, hq));  // r itself when r lies on the plane
    if (m == kNone) return;
    partner_[r] = m;
    partner_[m] = r;  // r is the first vertex at m's reflection
  }

  // The decoded vertex at the reflection of vertex r (not yet added), or kNone.
  template <class V>
  uint32_t mirror_of(const V& v, uint32_t r) const {
    int64_t q[3];
    reflect(v, r, q);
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
        const uint32_t pn = partner_of(nb);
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

  // The reflection of vertex r's position.
  template <class V>
  void reflect(const V& v, uint32_t r, int64_t to[3]) const {
    for (int k = 0; k < 3; ++k) to[k] = v[3 * size_t{r} + k];
    to[m_.axis] = m_.sum - to[m_.axis];
  }

 private:
  // Open addressing over vertex ids, compared by their positions (linear probing). A slot
  // holds the id in its low id_bits_ bits and the top bits of the position's hash above them,
  // so a probe past another position mostly ends at the slot itself: comparing positions reads
  // a random vertex, a cache miss, and at a load of 3/8 to 3/4 an absent position passes 1.5 to
  // 8 slots on average. Ids take as many bits as the expected vertices need (a 155k-vertex
  // mesh keeps 14 tag bits; 2^32 - 2 vertices none).
  static uint64_t hash(const int64_t* p) {
    uint64_t h = uint64_t(p[0]) * 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 31) ^ uint64_t(p[1])) * 0xC2B2AE3D27D4EB4Full;
    h = (h ^ (h >> 29) ^ uint64_t(p[2])) * 0x165667B19E3779F9ull;
    return h ^ (h >> 32);
  }
  void set_id_bits(size_t vertices) {
    // Ids up to 2^bits - 2: an all-ones id field never names a vertex, so kNone stays free.
    id_bits_ = 1;
    while (id_bits_ < 32 && (uint64_t{1} << id_bits_) - 1 <= vertices) ++id_bits_;
    id_mask_ = id_bits_ == 32 ? kNone : (1u << id_bits_) - 1;
    max_id_ = id_mask_;  // ids below it fit
  }
  uint32_t tag_of(uint64_t h) const { return id_bits_ == 32 ? 0 : uint32_t(h >> (32 + id_bits_)) << id_bits_; }
  uint32_t tagged(uint32_t id, uint64_t h) const { return tag_of(h) | id; }
  uint32_t id_at(size_t slot) const { return slots_[slot] == kNone ? kNone : slots_[slot] & id_mask_; }
  // The slot holding position p (hash h), or the empty slot where it would go.
  template <class V>
  size_t slot_of(const V& v, const int64_t* p, uint64_t h) const {
    const size_t mask = slots_.size() - 1;
    const uint32_t tag = tag_of(h);
    for (size_t i = h & mask;; i = (i + 1) & mask) {
      const uint32_t s = slots_[i];
      if (s == kNone) return i;
      if ((s & ~id_mask_) != tag) continue;
      const size_t x = 3 * size_t{s & id_mask_};
      if (v[x] == p[0] && v[x + 1] == p[1] && v[x + 2] == p[2]) return i;
    }
  }
  template <class V>
  uint32_t find(const V& v, const int64_t* p) const { return id_at(slot_of(v, p, hash(p))); }
  // A larger table (the load passed 3/4) or wider ids (vertex r does not fit): every id again.
  template <class V>
  void grow(const V& v, uint32_t r) {
    std::vector<uint32_t> ids;
    ids.reserve(count_);
    for (uint32_t s : slots_)
      if (s != kNone) ids.push_back(s & id_mask_);
    if (r >= max_id_) set_id_bits(size_t{r} + 1);
    size_t n = slots_.size();
    while (4 * (count_ + 1) > 3 * n) n *= 2;
    slots_.assign(n, kNone);
    for (uint32_t id : ids) {
      const int64_t p[3] = {v[3 * size_t{id}], v[3 * size_t{id} + 1], v[3 * size_t{id} + 2]};
      const uint64_t h = hash(p);
      slots_[slot_of(v, p, h)] = tagged(id, h);
    }
  }

  // Vertex v's partner: the first vertex at the reflection of v's position, or kNone. A vertex
  // repeating an earlier one's position has the partner of that position's owner (found in
  // repeats_, in the order added: a binary search; repeats are rare).
  uint32_t partner_of(uint32_t v) const {
    const uint32_t p = partner_[v];
    if (p != kRepeat) [[likely]] return p;
    const auto at = std::lower_bound(repeats_.begin(), repeats_.end(), std::pair(v, 0u));
    return at != repeats_.end() && at->first == v ? partner_[at->second] : kNone;  // (added in order)
  }

  // No vertex id (at most 2^32 - 3): a repeated position, whose owner is in repeats_.
  static constexpr uint32_t kRepeat = kNone - 1;
  Mirror m_;
  std::vector<uint32_t> slots_, partner_;
  std::vector<std::pair<uint32_t, uint32_t>> repeats_;  // (vertex, owner of its position)
  size_t count_ = 0;
  uint32_t id_bits_ = 32, id_mask_ = kNone, max_id_ = kNone;
  std::vector<uint32_t> out_;
};

// The encoder's choice: the bounding-box mid-plane of the axis with the most vertices whose
// reflection is another vertex, if that is more than `share` of them (a tenth for the
// encoder; judged on a sample of at most 4096 vertices against all of them, so that the test
// stays cheap at scale). The sample's reflections are hashed and every vertex looked up among
// them: memory for the sample only. v: a position_store.h integer store (v[3 * vertex +
// axis], size() values).
// threads: for the lookups (0: all cores); the answer is the same.
template <class V>
Mirror find_mirror(const V& v, double share = 0.1, unsigned threads = 1) {
  using Key = std::array<int64_t, 3>;
  const size_t n = v.size() / 3;
  Mirror best;
  if (n < 16) return best;
  const size_t stride = std::max<size_t>(1, n / 4096);
  size_t samples = 0;
  for (size_t i = 0; i < n; i += stride) ++samples;
  // Vertices in ranges (on threads from 64K vertices), each range with its own bounds and hits,
  // merged after.
  const size_t ranges = n >= 65536 ? std::min<size_t>(core::thread_count(threads), 8) : 1;
  std::vector<std::array<int64_t, 6>> bounds(ranges);  // per range: lo[3], hi[3]
  core::parallel_for(ranges, unsigned(ranges), [&](size_t r) {
    std::array<int64_t, 6>& o = bounds[r];
    o = {INT64_MAX, INT64_MAX, INT64_MAX, INT64_MIN, INT64_MIN, INT64_MIN};
    for (size_t i = n * r / ranges, end = n * (r + 1) / ranges; i < end; ++i)
      for (int a = 0; a < 3; ++a) {
        const int64_t x = v[3 * i + size_t(a)];
        o[a] = std::min(o[a], x), o[3 + a] = std::max(o[3 + a], x);
      }
  });
  int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = INT64_MAX, hi[a] = INT64_MIN;
    for (const auto& o : bounds) lo[a] = std::min(lo[a], o[a]), hi[a] = std::max(hi[a], o[3 + a]);
  }
  struct Probe {
    Key key;
    int axis;
    bool found;
  };
  std::vector<Probe> probes;
  probes.reserve(3 * samples);
  for (int a = 0; a < 3; ++a)
    for (size_t i = 0; i < n; i += stride) {
      Key k{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
      if (2 * k[a] == lo[a] + hi[a]) continue;  // on the plane: its own reflection
      k[a] = lo[a] + hi[a] - k[a];
      probes.push_back({k, a, false});
    }
  // Every vertex is looked up among the sample's reflections in a small open-addressed table
  // of their distinct keys (it stays in cache): a hash and a compare per vertex, where a
  // binary search over the sorted reflections cost 14 compares (a tenth of a 1M-quad encode).
  const auto by_key = [](const Probe& x, const Probe& y) { return x.key < y.key; };
  std::sort(probes.begin(), probes.end(), by_key);
  std::vector<size_t> starts;  // first probe of each distinct key
  for (size_t i = 0; i < probes.size(); ++i)
    if (i == 0 || probes[i].key != probes[i - 1].key) starts.push_back(i);
  const auto hash = [](const Key& k) {
    uint64_t h = uint64_t(k[0]) * 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 31) ^ uint64_t(k[1])) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 29) ^ uint64_t(k[2])) * 0x94D049BB133111EBull;
    return h ^ (h >> 32);
  };
  const size_t capacity = std::max<size_t>(16, size_t{1} << (1 + std::bit_width(starts.size())));
  constexpr uint32_t kEmpty = 0xffffffffu;
  std::vector<uint32_t> table(capacity, kEmpty);  // distinct key index
  for (uint32_t d = 0; d < starts.size(); ++d) {
    size_t at = hash(probes[starts[d]].key) & (capacity - 1);
    while (table[at] != kEmpty) at = (at + 1) & (capacity - 1);
    table[at] = d;
  }
  // Each range with its own hits (the sample's few).
  std::vector<std::vector<uint8_t>> hits(ranges, std::vector<uint8_t>(starts.size(), 0));
  core::parallel_for(ranges, unsigned(ranges), [&](size_t r) {
    std::vector<uint8_t>& hit = hits[r];
    for (size_t i = n * r / ranges, end = n * (r + 1) / ranges; i < end; ++i) {
      const Key k{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
      for (size_t at = hash(k) & (capacity - 1); table[at] != kEmpty; at = (at + 1) & (capacity - 1))
        if (probes[starts[table[at]]].key == k) {
          hit[table[at]] = 1;
          break;
        }
    }
  });
  std::vector<uint8_t>& hit = hits[0];
  for (size_t r = 1; r < ranges; ++r)
    for (size_t d = 0; d < hit.size(); ++d) hit[d] |= hits[r][d];
  for (size_t d = 0; d < starts.size(); ++d)
    for (size_t i = starts[d]; i < (d + 1 < starts.size() ? starts[d + 1] : probes.size()); ++i) probes[i].found = hit[d];
  size_t count[3] = {0, 0, 0}, best_count = size_t(double(samples) * share);
  for (const Probe& p : probes) count[p.axis] += p.found;
  for (int a = 0; a < 3; ++a)
    if (count[a] > best_count) best_count = count[a], best = {a, lo[a] + hi[a]};
  return best;
}

}  // namespace quadzip::geom
