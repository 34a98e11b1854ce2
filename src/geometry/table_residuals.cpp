#include "geometry/table_residuals.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <memory>

#include "core/status.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"

namespace quadzip::geom {

// What write() puts down, before the stream.
struct TableResiduals::Built {
  std::vector<std::vector<uint16_t>> freq, start;  // per context (empty: unused)
  std::vector<uint8_t> bytes;                       // range-coded
};

TableResiduals::TableResiduals() = default;
TableResiduals::~TableResiduals() = default;

namespace {

// The context of symbol i of the sequence: its vertex's prediction kind, coordinate i mod 3,
// pivot the class of the symbol before it (for x, the x of the vertex before).
int context_at(std::span<const uint8_t> symbols, std::span<const uint8_t> kinds, size_t i) {
  const int c = int(i % 3);
  const size_t before = c == 0 ? (i >= 3 ? i - 3 : SIZE_MAX) : i - 1;
  return table_context(kinds[i / 3], c, before == SIZE_MAX ? 0 : symbol_class(symbols[before]));
}

// The tables' models (FORMAT.md 6.6): a gamma for each table's symbol count, and one for
// frequencies per bit length of the frequency before it in the table (0 for the first).
struct TableModels {
  entropy::AdaptiveGamma used;
  entropy::AdaptiveGamma freq[entropy::kRansTableBits + 2];
};

constexpr double kRansBits = entropy::kRansTableBits;

template <class Io>
uint32_t code_frequency(Io& io, TableModels& m, uint32_t before, uint32_t f) {
  return entropy::code_gamma(io, m.freq[std::bit_width(before)], f);
}

TableResiduals::Built build_tables(std::span<const uint8_t> symbols, std::span<const uint8_t> kinds) {
  using Counts = std::array<uint64_t, kTableSymbols>;
  std::vector<Counts> counts(kTableContexts);
  for (Counts& c : counts) c.fill(0);
  for (size_t i = 0; i < symbols.size(); ++i) ++counts[size_t(context_at(symbols, kinds, i))][symbols[i]];
  // Per context its symbol count (0: unused; kSharedTable: the first kind's table of the same
  // coordinate and pivot) and every frequency but the last, which is what the others leave of
  // 4096. A context of another kind shares when that codes its values in fewer bits than its
  // own table would, the table's own bits (about 7 per frequency) included.
  TableResiduals::Built b;
  b.freq.resize(kTableContexts), b.start.resize(kTableContexts);
  entropy::EncodeIo io;
  TableModels models;
  auto bits_under = [&](const Counts& c, const std::vector<uint16_t>& f) {
    double bits = 0;
    for (size_t s = 0; s < c.size(); ++s) {
      if (!c[s]) continue;
      if (s >= f.size() || !f[s]) return double(INFINITY);  // not codable with f
      bits += double(c[s]) * (kRansBits - std::log2(double(f[s])));
    }
    return bits;
  };
  for (int ctx = 0; ctx < kTableContexts; ++ctx) {
    const Counts& c = counts[ctx];
    int used = kTableSymbols;
    while (used > 0 && c[used - 1] == 0) --used;
    if (!used) {
      entropy::code_gamma(io, models.used, 0);
      continue;
    }
    std::vector<uint16_t> f = entropy::normalize_counts(std::span(c).first(size_t(used)));
    if (ctx >= kTableBase) {
      const std::vector<uint16_t>& shared = b.freq[ctx % kTableBase];
      if (bits_under(c, shared) < bits_under(c, f) + 7.0 * used) {
        entropy::code_gamma(io, models.used, uint32_t(kSharedTable));
        b.freq[ctx] = shared, b.start[ctx] = b.start[ctx % kTableBase];
        continue;
      }
    }
    entropy::code_gamma(io, models.used, uint32_t(used));
    for (int s = 0; s + 1 < used; ++s) code_frequency(io, models, s ? f[s - 1] : 0, f[s]);
    b.start[ctx] = entropy::starts_of(f);
    b.freq[ctx] = std::move(f);
  }
  b.bytes = io.rc.finish();
  return b;
}

}  // namespace

const TableResiduals::Built& TableResiduals::build() {
  if (!built) built = std::make_unique<Built>(build_tables(symbols, kinds));
  return *built;
}

void TableResiduals::write(core::ByteWriter& out) {
  const Built& b = build();
  out.varint(b.bytes.size());
  out.bytes(b.bytes);
  // Last symbol first: the decoder reads them first to last.
  entropy::RansWriter w;
  uint32_t x[2] = {entropy::kRansLow, entropy::kRansLow};
  for (size_t i = symbols.size(); i-- > 0;) {
    const int ctx = context_at(symbols, kinds, i), s = symbols[i];
    w.put(x[i & 1], b.start[ctx][s], b.freq[ctx][s]);
  }
  const std::vector<uint8_t> stream = w.finish(x[0], x[1]);
  out.varint(stream.size());
  out.bytes(stream);
}

std::optional<Status> TableResiduals::read(core::ByteReader& in) {
  const auto truncated = [](const char* why) { return make_error(Error::kTruncated, why); };
  const auto corrupt = [](const char* why) { return make_error(Error::kCorrupt, why); };
  const uint64_t table_len = in.varint();
  if (!in.ok() || table_len > in.remaining()) return truncated("geometry tables truncated");
  entropy::DecodeIo io(in.bytes(table_len));
  TableModels models;
  for (int ctx = 0; ctx < kTableContexts; ++ctx) {
    const uint32_t used = entropy::code_gamma(io, models.used, 0);
    if (!io.failed && used == uint32_t{kSharedTable}) {
      // The first kind's table of the same coordinate and pivot, read before.
      if (ctx < kTableBase || !table_of[size_t(ctx % kTableBase)]) return corrupt("geometry table shares no table");
      table_of[size_t(ctx)] = table_of[size_t(ctx % kTableBase)];
      continue;
    }
    if (io.failed || used > uint32_t{kTableSymbols}) return corrupt("geometry table longer than the symbols");
    if (!used) continue;
    auto t = std::make_unique<Table>();
    t->start_freq.fill(entropy::kRansTableTotal << 16);  // past the last symbol: start 4096
    uint32_t sum = 0, before = 0;
    for (uint32_t s = 0; s < used; ++s) {
      // The last frequency is the rest; it must not be zero (the table would be shorter).
      const uint32_t f = s + 1 < used ? code_frequency(io, models, before, 0) : entropy::kRansTableTotal - sum;
      if (io.failed || f > entropy::kRansTableTotal - sum || (s + 1 == used && f == 0))
        return corrupt("geometry table frequencies do not sum to 4096");
      if (io.ran_out()) return truncated("geometry tables truncated");
      t->start_freq[s] = sum << 16 | f;
      sum += f, before = f;
    }
    for (uint32_t b = 0, s = 0; b < t->bucket.size(); ++b) {
      const uint32_t slot = b << kBucketBits;
      while ((t->start_freq[s + 1] >> 16) <= slot) ++s;
      t->bucket[b] = uint8_t(s);
    }
    table_of[size_t(ctx)] = t.get();
    tables.push_back(std::move(t));
  }
  if (io.ran_out()) return truncated("geometry tables truncated");
  const uint64_t len = in.varint();
  if (!in.ok() || len > in.remaining()) return truncated("geometry table stream truncated");
  rans.emplace(in.bytes(len));
  return std::nullopt;
}

}  // namespace quadzip::geom
