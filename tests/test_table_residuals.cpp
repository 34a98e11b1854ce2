// Format 12's static-table residuals: the rANS coder (entropy/rans.h) and its table
// normalisation, round trips of every geometry mode with tables, their size against format 13's
// adaptive models, the size threshold of ResidualCoding::kAuto, and forged tables and streams.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "quadzip/analysis.h"
#include "stream/container.h"
#include "core/byte_io.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"
#include "entropy/rans.h"
#include "forge.h"
#include "geometry/geometry_codec.h"
#include "geometry/table_residuals.h"
#include "quadzip/io.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

double code_bits(std::span<const uint64_t> counts, std::span<const uint16_t> freq) {
  double bits = 0;
  for (size_t s = 0; s < counts.size(); ++s)
    if (counts[s]) bits -= double(counts[s]) * std::log2(freq[s] / double(entropy::kRansTableTotal));
  return bits;
}

double entropy_bits(std::span<const uint64_t> counts) {
  uint64_t total = 0;
  for (uint64_t c : counts) total += c;
  double bits = 0;
  for (uint64_t c : counts)
    if (c) bits -= double(c) * std::log2(double(c) / double(total));
  return bits;
}

}  // namespace

TEST(Rans, NormalizedCountsSumToTheTableAndKeepEverySymbol) {
  std::mt19937 rng(81);
  for (int trial = 0; trial < 400; ++trial) {
    const size_t n = 1 + rng() % geom::kTableSymbols;
    std::vector<uint64_t> counts(n, 0);
    const int shape = trial % 4;
    for (size_t s = 0; s < n; ++s) {
      if (rng() % 3 == 0) continue;  // unused symbols stay at zero
      counts[s] = shape == 0 ? 1 + rng() % 10 : shape == 1 ? 1 + rng() % 100000 : shape == 2 ? 1 : uint64_t{1} << (rng() % 40);
    }
    if (shape == 2) counts[rng() % n] = 50000000;  // one symbol nearly always, many rare ones
    uint64_t total = 0;
    for (uint64_t c : counts) total += c;
    if (!total) counts[0] = total = 1;
    const std::vector<uint16_t> f = entropy::normalize_counts(counts);
    ASSERT_EQ(f.size(), n);
    uint32_t sum = 0;
    for (size_t s = 0; s < n; ++s) {
      sum += f[s];
      EXPECT_EQ(f[s] > 0, counts[s] > 0) << trial << " symbol " << s;
    }
    EXPECT_EQ(sum, entropy::kRansTableTotal) << trial;
    // Close to the counts' own entropy: what 12-bit frequencies can do (the rare symbols of
    // shape 2 hold at least 1/4096 each, which costs the common one a little).
    const double ideal = entropy_bits(counts), coded = code_bits(counts, f);
    EXPECT_GE(coded, ideal - 1e-6 * double(total)) << trial;
    EXPECT_LE(coded, ideal * 1.01 + 0.05 * double(total) + 64) << trial << " shape " << shape;
  }
  // Near-uniform counts over a few symbols code within 0.1 % of their entropy.
  const std::vector<uint64_t> even = {1000, 1001, 999, 3000, 0, 2000};
  const std::vector<uint16_t> f = entropy::normalize_counts(even);
  EXPECT_LT(code_bits(even, f), entropy_bits(even) * 1.001);
}

TEST(Rans, InterleavedStatesRoundTripAnySequence) {
  std::mt19937 rng(82);
  for (int trial = 0; trial < 60; ++trial) {
    // Three contexts with their own tables; each symbol's context is random (known to both).
    const int nctx = 3;
    std::vector<std::vector<uint16_t>> freq(nctx), start(nctx);
    for (int c = 0; c < nctx; ++c) {
      std::vector<uint64_t> counts(1 + rng() % 40);
      for (uint64_t& x : counts) x = rng() % 4 == 0 ? 0 : 1 + rng() % (trial % 2 ? 5 : 5000);
      counts[0] += trial % 3 == 0 ? 1000000 : 1;  // a near-certain symbol sometimes (freq 4096 - n)
      freq[c] = entropy::normalize_counts(counts);
      start[c] = entropy::starts_of(freq[c]);
    }
    const size_t n = trial == 0 ? 0 : rng() % 5000;
    std::vector<int> ctx(n), sym(n);
    for (size_t i = 0; i < n; ++i) {
      ctx[i] = int(rng() % nctx);
      do sym[i] = int(rng() % freq[ctx[i]].size());
      while (!freq[ctx[i]][sym[i]]);
    }
    entropy::RansWriter w;
    uint32_t x[2] = {entropy::kRansLow, entropy::kRansLow};
    for (size_t i = n; i-- > 0;) w.put(x[i & 1], start[ctx[i]][sym[i]], freq[ctx[i]][sym[i]]);
    const std::vector<uint8_t> stream = w.finish(x[0], x[1]);
    auto decode_all = [&](std::span<const uint8_t> bytes, bool& exact) {
      entropy::RansReader r(bytes);
      exact = true;
      for (size_t i = 0; i < n; ++i) {
        const int c = ctx[i], which = int(i & 1);
        const uint32_t slot = r.slot(which);
        int s = 0;
        while (uint32_t(start[c][s]) + freq[c][s] <= slot) ++s;
        exact = exact && s == sym[i];
        r.advance(which, start[c][s], freq[c][s]);
      }
      return r;
    };
    bool exact;
    const entropy::RansReader whole = decode_all(stream, exact);
    EXPECT_TRUE(exact) << trial;
    EXPECT_TRUE(whole.finished()) << trial;
    EXPECT_EQ(whole.overrun(), 0u);
    // Cut short: words are invented (counted) and the ending is not an encoder's.
    const entropy::RansReader cut = decode_all(std::span(stream).first(stream.size() - 2), exact);
    EXPECT_FALSE(cut.finished()) << trial;
    EXPECT_GT(cut.overrun(), 0u) << trial;
    // A word too many, or an odd byte: not an encoder's ending either.
    std::vector<uint8_t> longer = stream;
    longer.insert(longer.end(), {0, 0});
    EXPECT_FALSE(decode_all(longer, exact).finished()) << trial;
    longer.pop_back();
    EXPECT_FALSE(decode_all(longer, exact).finished()) << trial;
  }
}

namespace {

struct Coded {
  std::vector<uint8_t> bytes;
  EncodeReport report;
};

// One geometry section (no parts), whose residual coding these tests are about.
Coded encode_with(const Mesh& m, uint32_t bits, ResidualCoding residuals) {
  EncodeOptions o;
  o.quantization_bits = bits;
  o.residual_coding = residuals;
  o.part_faces = 0;
  Coded c;
  auto e = encode(m, o, &c.report);
  EXPECT_TRUE(e.ok()) << e.status().message;
  if (e.ok()) c.bytes = std::move(e.value());
  return c;
}

// A shuffled torus of m x n quads whose positions sit on a 3-decimal grid, symmetric about z = 0.
Mesh decimal_torus(std::mt19937& rng, uint32_t m, uint32_t n) {
  Mesh t = qt::torus_grid(m, n);
  const double kTau = 6.283185307179586;
  for (uint32_t i = 0; i < m; ++i)
    for (uint32_t j = 0; j < n; ++j) {
      const double u = kTau * i / m, v = kTau * j / n, ring = 3 + std::cos(v) + 0.05 * std::sin(7 * u);
      const double p[3] = {ring * std::cos(u), ring * std::sin(u), std::sin(v)};
      for (int k = 0; k < 3; ++k) t.positions[3 * (size_t{i} * n + j) + k] = float(std::round(p[k] * 1000) / 1000);
    }
  return qt::relabel(rng, t);
}

}  // namespace

TEST(TableResiduals, EveryModeRoundTripsNearTheAdaptiveSize) {
  std::mt19937 rng(83);
  struct Case {
    const char* what;
    Mesh m;
    uint32_t bits;
    geom::Mode mode;
  };
  std::vector<Case> cases;
  const Mesh grid = decimal_torus(rng, 120, 100);  // mirror-symmetric: copies in the integer modes
  Mesh jitter = grid;
  for (float& x : jitter.positions) x += float(rng() % 100000) * 1e-8f;  // off any decimal grid
  Mesh escapes = grid;
  for (size_t i = 0; i < escapes.positions.size(); i += 97) escapes.positions[i] += 1e-5f;  // a few off the grid
  Mesh wide = grid;  // a 3-decimal grid beyond int32: decoded in int64
  for (size_t i = 0; i < 30; i += 3) wide.positions[i] = 3000000.0f + float(i);
  cases.push_back({"decimal, mirror copies", grid, 0, geom::Mode::kDecimal});
  cases.push_back({"decimal with escapes", escapes, 0, geom::Mode::kDecimal});
  cases.push_back({"decimal beyond int32", wide, 0, geom::Mode::kDecimal});
  cases.push_back({"float", jitter, 0, geom::Mode::kFloat});
  cases.push_back({"14 bits", jitter, 14, geom::Mode::kQuantized});
  cases.push_back({"11 bits, mirror copies", grid, 11, geom::Mode::kQuantized});
  cases.push_back({"24 bits", jitter, 24, geom::Mode::kQuantized});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Coded tables = encode_with(c.m, c.bits, ResidualCoding::kTables);
    const Coded adaptive = encode_with(c.m, c.bits, ResidualCoding::kAdaptive);
    ASSERT_FALSE(tables.bytes.empty() || adaptive.bytes.empty());
    EXPECT_EQ(tables.report.format, kFormatMajor);
    EXPECT_EQ(tables.report.geometry_mode, uint32_t(c.mode));
    auto info = inspect(tables.bytes);
    ASSERT_TRUE(info.ok()) << info.status().message;
    EXPECT_TRUE(info.value().residual_tables);
    EXPECT_FALSE(inspect(adaptive.bytes).value().residual_tables);
    auto d = decode(tables.bytes);
    ASSERT_TRUE(d.ok()) << d.status().message;
    const double tol = c.bits ? tables.report.max_error * 1.0001 + 1e-6 : 0;
    const auto bad = io::compare_roundtrip(c.m, d.value(), tables.report, tol);
    EXPECT_FALSE(bad.has_value()) << bad.value_or("");
    // 12,000 vertices: the tables' few hundred bytes and fixed frequencies cost a few percent
    // (under 1 % from 100,000 vertices up: docs/JOURNAL.md 18).
    const double t = double(tables.report.bytes_geometry), a = double(adaptive.report.bytes_geometry);
    std::printf("  %s: tables %.0f B, adaptive %.0f B (%+.2f %%)\n", c.what, t, a, 100 * (t / a - 1));
    EXPECT_LT(t, 1.08 * a) << t << " vs " << a;
    EXPECT_GT(t, 0.97 * a) << t << " vs " << a;
  }
}

TEST(TableResiduals, AutoTakesTablesFrom65536Vertices) {
  std::mt19937 rng(84);
  const Mesh at = qt::relabel(rng, qt::torus_grid(256, 256)), below = qt::relabel(rng, qt::torus_grid(255, 256));
  ASSERT_EQ(at.vertex_count(), 65536u);
  for (uint32_t bits : {0u, 12u}) {
    SCOPED_TRACE(bits);
    const Coded a = encode_with(at, bits, ResidualCoding::kAuto), b = encode_with(below, bits, ResidualCoding::kAuto);
    EXPECT_TRUE(inspect(a.bytes).value().residual_tables);
    EXPECT_FALSE(inspect(b.bytes).value().residual_tables);
    auto d = decode(a.bytes);
    ASSERT_TRUE(d.ok()) << d.status().message;
    EXPECT_FALSE(io::compare_roundtrip(at, d.value(), a.report, bits ? a.report.max_error * 1.0001 + 1e-6 : 0).has_value());
  }
}

// Auto takes tables only where they cost at most 1 % of the section more than the adaptive
// models: not on a regular subdivision surface (long runs of exactly predicted vertices, which
// adaptive models follow and fixed frequencies do not: 40 % larger), but on a jittered torus.
TEST(TableResiduals, AutoKeepsAdaptiveModelsWhereTablesCostMore) {
  auto obj = io::read_obj(QZ_CORPUS_DIR "/osd_hbr_catmark_edgecorner_level4.obj");
  ASSERT_TRUE(obj.ok()) << "corpus not found at " QZ_CORPUS_DIR;
  auto regular = quadify(obj.value().mesh);
  ASSERT_TRUE(regular.ok());
  ASSERT_GE(regular.value().vertex_count(), 65536u);
  std::mt19937 rng(86);
  Mesh jittered = qt::relabel(rng, qt::torus_grid(260, 260));
  for (float& x : jittered.positions) x += float(rng() % 1000) * 1e-4f;
  struct Case { const char* what; const Mesh& m; bool tables; };
  for (const Case& c : {Case{"regular subdivision", regular.value(), false}, Case{"jittered torus", jittered, true}})
    for (uint32_t bits : {0u, 14u}) {
      SCOPED_TRACE(std::string(c.what) + ", bits " + std::to_string(bits));
      const Coded a = encode_with(c.m, bits, ResidualCoding::kAuto);
      const Coded t = encode_with(c.m, bits, ResidualCoding::kTables);
      const Coded m = encode_with(c.m, bits, ResidualCoding::kAdaptive);
      EXPECT_EQ(inspect(a.bytes).value().residual_tables, c.tables);
      EXPECT_EQ(a.bytes, c.tables ? t.bytes : m.bytes);
      const double section = double(m.report.bytes_geometry), extra = double(t.report.bytes_geometry) - section;
      if (c.tables) EXPECT_LE(extra, 0.01 * section + 64);
      else EXPECT_GT(extra, 0.01 * section);
    }
}

namespace {

// Where the parts of a format 13 quantized geometry section (no mirror field) lie.
struct TableLayout {
  size_t coding = 0;          // the residual-coding byte
  size_t tables = 0, tables_size = 0;  // the range-coded tables (after their varint length)
  size_t stream_length = 0;   // the rANS stream's varint length
  size_t stream = 0, stream_size = 0;
};

TableLayout layout_of(std::span<const uint8_t> g) {
  TableLayout l;
  core::ByteReader in(g);
  EXPECT_EQ(in.u8(), uint8_t(geom::Mode::kQuantized));
  in.bytes(17);                    // bits, box
  EXPECT_EQ(in.u8(), 0);           // mirror field off
  l.coding = in.position();
  EXPECT_EQ(in.u8(), 1);           // tables
  l.tables_size = size_t(in.varint());
  l.tables = in.position();
  in.bytes(l.tables_size);
  l.stream_length = in.position();
  l.stream_size = size_t(in.varint());
  l.stream = in.position();
  EXPECT_TRUE(in.ok());
  return l;
}

// Tables coded as FORMAT.md 6.6 says: per context (360) a gamma symbol count and gamma
// frequencies (all but the last; none for a shared table, 125 entries here), by the models of
// the spec; `tables` lists the contexts' frequencies.
std::vector<uint8_t> forged_tables(const std::vector<std::vector<uint32_t>>& tables) {
  entropy::EncodeIo io;
  entropy::AdaptiveGamma used, freq[entropy::kRansTableBits + 2];
  for (int ctx = 0; ctx < geom::kTableContexts; ++ctx) {
    const std::vector<uint32_t> t = size_t(ctx) < tables.size() ? tables[size_t(ctx)] : std::vector<uint32_t>{};
    entropy::code_gamma(io, used, uint32_t(t.size()));
    if (t.size() == size_t{geom::kSharedTable}) continue;  // a shared table: no frequencies
    for (size_t s = 0; s + 1 < t.size(); ++s) entropy::code_gamma(io, freq[std::bit_width(s ? t[s - 1] : 0u)], t[s]);
  }
  return io.rc.finish();
}

}  // namespace

TEST(TableResiduals, ForgedTablesAndStreamsAreRejected) {
  std::mt19937 rng(85);
  Mesh m = qt::relabel(rng, qt::torus_grid(30, 24));
  for (float& x : m.positions) x += float(rng() % 1000) * 1e-4f;
  const Coded c = encode_with(m, 14, ResidualCoding::kTables);
  auto parts = read_container(c.bytes);
  ASSERT_TRUE(parts.ok());
  const std::vector<uint8_t> geo(parts.value().sections[1].bytes.begin(), parts.value().sections[1].bytes.end());
  const TableLayout l = layout_of(geo);
  ASSERT_GT(l.tables_size, 4u);
  auto with_geometry = [&](std::vector<uint8_t> g) {
    std::vector<Section> s = parts.value().sections;
    s[1].bytes = g;
    return decode(write_container(s, parts.value().major, parts.value().minor));
  };
  ASSERT_TRUE(with_geometry(geo).ok());
  auto expect_error = [&](std::vector<uint8_t> g, Error code, const char* what) {
    auto d = with_geometry(std::move(g));
    ASSERT_FALSE(d.ok()) << what;
    EXPECT_EQ(d.status().code, code) << what << ": " << d.status().message;
  };
  {
    std::vector<uint8_t> g = geo;
    g[l.coding] = 2;
    expect_error(g, Error::kCorrupt, "unknown coding");
  }
  // The section with other tables (and the stream as it was).
  auto with_tables = [&](const std::vector<uint8_t>& t) {
    core::ByteWriter g;
    g.bytes(std::span(geo).first(l.coding + 1));
    g.varint(t.size());
    g.bytes(t);
    g.bytes(std::span(geo).subspan(l.stream_length));
    return std::move(g.buffer());
  };
  {
    // Written from the spec alone: every context's table the single symbol "class 0", an empty
    // rANS stream (both states at 2^16), no range-coded bytes, no bypass bits. Every residual
    // is then 0 and the mesh decodes, each vertex at its prediction.
    const std::vector<std::vector<uint32_t>> zero(geom::kTableContexts, std::vector<uint32_t>{1});
    core::ByteWriter g;
    g.bytes(std::span(geo).first(l.coding + 1));
    const std::vector<uint8_t> t = forged_tables(zero);
    g.varint(t.size());
    g.bytes(t);
    g.varint(8);
    g.bytes(std::vector<uint8_t>{1, 0, 0, 0, 1, 0, 0, 0});
    g.varint(0);
    auto d = with_geometry(g.buffer());
    ASSERT_TRUE(d.ok()) << d.status().message;
    ASSERT_EQ(d.value().vertex_count(), m.vertex_count());
    for (size_t i = 3; i < d.value().positions.size(); ++i) ASSERT_EQ(d.value().positions[i], d.value().positions[i % 3]);
  }
  expect_error(with_tables(forged_tables({std::vector<uint32_t>(geom::kTableSymbols + 2, 1)})), Error::kCorrupt,
               "a table longer than the symbols");
  expect_error(with_tables(forged_tables({{4000, 200, 1}})), Error::kCorrupt, "frequencies beyond 4096");
  expect_error(with_tables(forged_tables({{4000, 96, 0}})), Error::kCorrupt, "a last frequency of zero");
  {
    // A shared table (symbol count 125): only for the later kinds, and only of a table there.
    std::vector<std::vector<uint32_t>> shared(geom::kTableContexts);
    shared[0] = std::vector<uint32_t>(geom::kTableSymbols + 1, 0);  // the marker in the first kind
    auto d = with_geometry(with_tables(forged_tables(shared)));
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.status().message, "geometry table shares no table");
    shared[0].clear();
    shared[geom::kTableBase + 5] = std::vector<uint32_t>(geom::kTableSymbols + 1, 0);  // context 5 has no table
    d = with_geometry(with_tables(forged_tables(shared)));
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.status().message, "geometry table shares no table");
    // Sharing an existing one is fine as far as the tables go.
    shared[5] = {1};
    auto e = with_geometry(with_tables(forged_tables(shared)));
    if (!e.ok()) EXPECT_NE(e.status().message, "geometry table shares no table");
  }
  expect_error(std::vector<uint8_t>(geo.begin(), geo.begin() + long(l.tables + l.tables_size / 2)), Error::kTruncated,
               "cut in the tables");
  {
    // The tables' bytes cut short (their length too): frequencies invented past their end.
    const std::vector<uint8_t> t(geo.begin() + long(l.tables), geo.begin() + long(l.tables + l.tables_size / 3));
    EXPECT_FALSE(with_geometry(with_tables(t)).ok());
  }
  // The section with another rANS stream in place of its own.
  auto with_stream = [&](std::vector<uint8_t> stream) {
    core::ByteWriter g;
    g.bytes(std::span(geo).first(l.stream_length));
    g.varint(stream.size());
    g.bytes(stream);
    g.bytes(std::span(geo).subspan(l.stream + l.stream_size));
    return std::move(g.buffer());
  };
  const std::vector<uint8_t> stream(geo.begin() + long(l.stream), geo.begin() + long(l.stream + l.stream_size));
  ASSERT_TRUE(with_geometry(with_stream(stream)).ok());
  {
    std::vector<uint8_t> longer = stream;
    longer.insert(longer.end(), {0x12, 0x34});
    expect_error(with_stream(longer), Error::kCorrupt, "a word left over");
    longer.pop_back();
    expect_error(with_stream(longer), Error::kCorrupt, "an odd byte left over");
    // One word shorter: the last word is invented, and the ending is no encoder's.
    const std::vector<uint8_t> shorter(stream.begin(), stream.end() - 2);
    EXPECT_FALSE(with_geometry(with_stream(shorter)).ok());
    expect_error(with_stream({}), Error::kTruncated, "no stream");
  }
  // Random forgeries of the section: an error, or every vertex with a finite position.
  const int rejected = qt::forged_sweep(rng, c.bytes, SectionId::kGeometry, 1500, [&](const Mesh& dm, const auto&) {
    ASSERT_EQ(dm.vertex_count(), m.vertex_count());
    for (float x : dm.positions) ASSERT_TRUE(std::isfinite(x));
  });
  EXPECT_GT(rejected, 300);
}
