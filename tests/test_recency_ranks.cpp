// The move-to-front ranks of the attribute coder's value repeats (src/attributes/recency_ranks.h)
// against a plain move-to-front list, through the tree's growth.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "attributes/recency_ranks.h"

using quadzip::attr::RecencyRanks;

TEST(RecencyRanks, MatchAMoveToFrontList) {
  std::mt19937 rng(7);
  RecencyRanks ranks;
  std::vector<uint32_t> list;  // most recent first
  for (int step = 0; step < 20000; ++step) {
    if (list.empty() || rng() % 4 == 0) {
      const uint32_t id = ranks.add();
      ASSERT_EQ(id, ranks.size() - 1);
      list.insert(list.begin(), id);
    } else {
      // Mostly recent values, sometimes any: both ends of the tree are exercised.
      const uint32_t r = rng() % 2 ? uint32_t(rng() % std::min<size_t>(list.size(), 8)) : uint32_t(rng() % list.size());
      ASSERT_EQ(ranks.at(r), list[r]) << "step " << step;
      const uint32_t id = list[r];
      ASSERT_EQ(ranks.rank(id), r);
      ranks.touch(id);
      list.erase(list.begin() + r), list.insert(list.begin(), id);
    }
    ASSERT_EQ(ranks.size(), list.size());
  }
  for (uint32_t r = 0; r < list.size(); r += 97) EXPECT_EQ(ranks.rank(list[r]), r);
}
