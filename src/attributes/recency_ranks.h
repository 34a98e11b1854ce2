// Distinct values ranked by how recently they were last used (move-to-front ranks) in
// O(log n) per operation: each distinct value sits at the time stamp of its last use in a
// Fenwick tree of occupied stamps, so its rank is the number of occupied stamps after its own,
// and the value of a rank is an order-statistic search. Used by the attribute coder's value
// repeats (docs/FORMAT.md 8.2): an entry whose value equals an earlier entry's codes the rank
// of that value instead of the value. A plain move-to-front list would be O(n) per use, which
// a hostile table of a million distinct values turns quadratic.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

namespace quadzip::attr {

class RecencyRanks {
 public:
  uint32_t size() const { return distinct_; }

  // A value not seen before becomes the most recent; returns its id (0, 1, 2, ... in order).
  uint32_t add() {
    stamp_of_.push_back(0);
    const uint32_t id = uint32_t(stamp_of_.size() - 1);
    place(id);
    ++distinct_;
    return id;
  }

  // How many distinct values were used more recently than `id`.
  uint32_t rank(uint32_t id) const { return distinct_ - prefix(stamp_of_[id]); }

  // The value of a rank (< size()).
  uint32_t at(uint32_t rank) const {
    uint32_t want = distinct_ - rank, pos = 0;  // the want-th occupied stamp from the oldest
    for (uint32_t step = std::bit_floor(uint32_t(tree_.size())); step; step >>= 1)
      if (pos + step <= tree_.size() && tree_[pos + step - 1] < want) pos += step, want -= tree_[pos - 1];
    return id_at_[pos];
  }

  // `id` was used again: it becomes the most recent.
  void touch(uint32_t id) {
    change(stamp_of_[id], -1);
    stamp_of_[id] = 0;
    place(id);
  }

 private:
  // Stamps are 1-based Fenwick positions; tree_ grows by doubling (rebuilt from the occupancy
  // of stamp_of_), so its size follows the uses so far, never a count from the stream.
  void place(uint32_t id) {
    const uint32_t stamp = uint32_t(id_at_.size()) + 1;
    if (stamp > tree_.size()) grow(stamp);
    id_at_.push_back(id);
    stamp_of_[id] = stamp;
    change(stamp, +1);
  }
  void grow(uint32_t need) {
    tree_.assign(std::max<size_t>(64, std::bit_ceil(size_t{need})), 0);
    for (const uint32_t stamp : stamp_of_)
      if (stamp) change(stamp, +1);
  }
  void change(uint32_t stamp, int delta) {
    for (uint32_t i = stamp; i <= tree_.size(); i += i & (0 - i)) tree_[i - 1] += uint32_t(delta);
  }
  uint32_t prefix(uint32_t stamp) const {
    uint32_t s = 0;
    for (uint32_t i = stamp; i; i -= i & (0 - i)) s += tree_[i - 1];
    return s;
  }

  std::vector<uint32_t> tree_;      // Fenwick sums of occupied stamps
  std::vector<uint32_t> id_at_;     // stamp - 1 -> the id that used it (only the latest counts)
  std::vector<uint32_t> stamp_of_;  // id -> its current stamp (0 while being placed)
  uint32_t distinct_ = 0;
};

}  // namespace quadzip::attr
