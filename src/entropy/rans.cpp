#include "entropy/rans.h"

#include <algorithm>
#include <cmath>

namespace quadzip::entropy {

std::vector<uint16_t> normalize_counts(std::span<const uint64_t> counts) {
  uint64_t total = 0;
  for (uint64_t c : counts) total += c;
  std::vector<uint16_t> freq(counts.size(), 0);
  if (total == 0) return freq;
  // Proportional shares, rounded, each counted symbol at least 1.
  int64_t sum = 0;
  for (size_t s = 0; s < counts.size(); ++s) {
    if (!counts[s]) continue;
    const double share = double(counts[s]) * kRansTableTotal / double(total);
    freq[s] = uint16_t(std::clamp<double>(std::floor(share + 0.5), 1, kRansTableTotal));
    sum += freq[s];
  }
  // Settle the difference one unit at a time where it costs least: take from the symbol whose
  // code length grows least per unit (count / freq smallest, among freq > 1), give to the one
  // whose shrinks most (count / freq largest). At most a few hundred steps.
  while (sum != kRansTableTotal) {
    size_t best = counts.size();
    double best_rate = 0;
    for (size_t s = 0; s < counts.size(); ++s) {
      if (!counts[s] || (sum > int64_t{kRansTableTotal} && freq[s] <= 1)) continue;
      const double rate = double(counts[s]) / freq[s];
      const bool better = sum > int64_t{kRansTableTotal} ? rate < best_rate : rate > best_rate;
      if (best == counts.size() || better) best = s, best_rate = rate;
    }
    if (sum > int64_t{kRansTableTotal}) --freq[best], --sum;
    else ++freq[best], ++sum;
  }
  return freq;
}

}  // namespace quadzip::entropy
