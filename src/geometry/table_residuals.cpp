#include "geometry/table_residuals.h"

#include <bit>

#include "core/status.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"

namespace quadzip::geom {
namespace {

// The context of symbol i of the sequence: coordinate i mod 3, pivot the class of the symbol
// before it (for x, the x of the vertex before).
int context_at(std::span<const uint8_t> symbols, size_t i) {
  const int c = int(i % 3);
  const size_t before = c == 0 ? (i >= 3 ? i - 3 : SIZE_MAX) : i - 1;
  return table_context(c, before == SIZE_MAX ? 0 : symbol_class(symbols[before]));
}

}  // namespace

namespace {

// The tables' models (FORMAT.md 6.6): a gamma for each table's symbol count, and one for
// frequencies per bit length of the frequency before it in the table (0 for the first).
struct TableModels {
  entropy::AdaptiveGamma used;
  entropy::AdaptiveGamma freq[entropy::kRansTableBits + 2];
};

template <class Io>
uint32_t code_frequency(Io& io, TableModels& m, uint32_t before, uint32_t f) {
  return entropy::code_gamma(io, m.freq[std::bit_width(before)], f);
}

}  // namespace

void TableResiduals::write(core::ByteWriter& out) const {
  std::vector<std::array<uint64_t, kTableSymbols>> counts(kTableContexts);
  for (auto& c : counts) c.fill(0);
  for (size_t i = 0; i < symbols.size(); ++i) ++counts[context_at(symbols, i)][symbols[i]];
  // The tables, range-coded: per context its symbol count (0: unused) and every frequency but
  // the last, which is what the others leave of 4096.
  std::vector<std::vector<uint16_t>> freq(kTableContexts), start(kTableContexts);
  entropy::EncodeIo io;
  TableModels models;
  for (int ctx = 0; ctx < kTableContexts; ++ctx) {
    int used = kTableSymbols;
    while (used > 0 && counts[ctx][used - 1] == 0) --used;
    entropy::code_gamma(io, models.used, uint32_t(used));
    if (!used) continue;
    freq[ctx] = entropy::normalize_counts(std::span(counts[ctx]).first(size_t(used)));
    start[ctx] = entropy::starts_of(freq[ctx]);
    for (int s = 0; s + 1 < used; ++s) code_frequency(io, models, s ? freq[ctx][s - 1] : 0, freq[ctx][s]);
  }
  const std::vector<uint8_t> table_bytes = io.rc.finish();
  out.varint(table_bytes.size());
  out.bytes(table_bytes);
  // Last symbol first: the decoder reads them first to last.
  entropy::RansWriter w;
  uint32_t x[2] = {entropy::kRansLow, entropy::kRansLow};
  for (size_t i = symbols.size(); i-- > 0;) {
    const int ctx = context_at(symbols, i), s = symbols[i];
    w.put(x[i & 1], start[ctx][s], freq[ctx][s]);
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
    if (io.failed || used > uint32_t{kTableSymbols}) return corrupt("geometry table longer than the symbols");
    if (!used) continue;
    auto t = std::make_unique<Table>();
    t->start_freq.fill(0);
    uint32_t sum = 0, before = 0;
    for (uint32_t s = 0; s < used; ++s) {
      // The last frequency is the rest; it must not be zero (the table would be shorter).
      const uint32_t f = s + 1 < used ? code_frequency(io, models, before, 0) : entropy::kRansTableTotal - sum;
      if (io.failed || f > entropy::kRansTableTotal - sum || (s + 1 == used && f == 0))
        return corrupt("geometry table frequencies do not sum to 4096");
      if (io.ran_out()) return truncated("geometry tables truncated");
      t->start_freq[s] = sum << 16 | f;
      std::fill_n(t->symbol.begin() + sum, f, uint8_t(s));
      sum += f, before = f;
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
