// Hostile streams: every truncation, random byte changes, forged sections with a valid CRC,
// huge counts. Each must give an error or an exact/valid mesh, never a crash or a hang.
#include <gtest/gtest.h>

#include <random>

#include "quadzip/analysis.h"
#include "connectivity/edge_table.h"
#include "connectivity/edge_table_testing.h"
#include "connectivity/forward_codec.h"
#include "stream/container.h"
#include "forge.h"
#include "geometry/manifold_check.h"
#include "geometry/topology.h"
#include "core/byte_io.h"
#include "core/crc32.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

std::vector<Mesh> samples() {
  std::mt19937 rng(9);
  return {qt::cube_grid(1), qt::torus_grid(3, 4),
          qt::delete_faces(rng, qt::torus_grid(6, 7), 0.15),  // holes + handles
          qt::merge({qt::tube(3, 2), qt::cube_grid(2)}),
          // triangles with holes, shuffled: two-way split targets
          qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::torus_grid(7, 6), 0.1), 1.0))};
}

std::vector<uint8_t> encoded(const Mesh& m) {
  auto e = encode(m);
  EXPECT_TRUE(e.ok());
  return e.value();
}

// Rewrites the header's CRC so that the forged payload reaches the decoder proper.
void fix_crc(std::vector<uint8_t>& s) {
  const uint32_t crc = core::crc32(std::span(s).subspan(20));
  for (int i = 0; i < 4; ++i) s[16 + i] = uint8_t(crc >> (8 * i));
}

std::vector<uint8_t> with_connectivity(const std::vector<uint8_t>& conn, size_t nv,
                                       uint8_t major = 1) {
  core::ByteWriter p;
  p.u8(1), p.varint(conn.size()), p.bytes(conn);
  p.u8(2), p.varint(12 * nv);
  for (size_t i = 0; i < 3 * nv; ++i) p.f32(0.0f);
  core::ByteWriter out;
  const uint8_t magic[] = {'Q', 'Z', 'I', 'P'};
  out.bytes(magic), out.u8(major), out.u8(0), out.u16(0), out.u64(p.size());
  out.u32(core::crc32(p.buffer()));
  out.bytes(p.buffer());
  return out.buffer();
}

}  // namespace

TEST(Corrupt, EveryTruncationIsRejected) {
  for (const Mesh& m : samples()) {
    const auto s = encoded(m);
    for (size_t n = 0; n < s.size(); ++n) {
      std::vector<uint8_t> cut(s.begin(), s.begin() + n);  // fresh allocation: ASan sees overreads
      auto d = decode(cut);
      ASSERT_FALSE(d.ok()) << "prefix of " << n << " bytes decoded";
      EXPECT_TRUE(d.status().code == Error::kTruncated || d.status().code == Error::kBadMagic)
          << n << ": " << d.status().message;
    }
  }
}

TEST(Corrupt, RandomByteChangesAreRejectedOrExact) {
  std::mt19937 rng(5);
  int rejected = 0, exact = 0;
  for (const Mesh& m : samples()) {
    const auto s = encoded(m);
    const auto good = decode(s);
    ASSERT_TRUE(good.ok());
    for (int i = 0; i < 500; ++i) {
      auto t = s;
      const int changes = 1 + i % 3;
      for (int c = 0; c < changes; ++c) t[rng() % t.size()] ^= uint8_t(1 + rng() % 255);
      auto d = decode(t);
      if (!d.ok()) { ++rejected; continue; }
      ++exact;
      EXPECT_EQ(d.value().face_indices, good.value().face_indices);
      EXPECT_EQ(d.value().positions, good.value().positions);
    }
  }
  EXPECT_GT(rejected, 1900);
}

TEST(Corrupt, ForgedConnectivityWithValidChecksumNeverCrashes) {
  // Mutations of the connectivity section with the CRC recomputed: the decoder's own checks
  // must hold. Anything that decodes must be a valid manifold (decode() verifies it).
  std::mt19937 rng(6);
  int errors = 0, valid = 0;
  for (const Mesh& m : samples()) {
    const auto s = encoded(m);
    const size_t conn_end = 20 + 2 + s[21];  // small samples: one-byte section size varint
    ASSERT_LT(s[21], 128);
    for (int i = 0; i < 1500; ++i) {
      auto t = s;
      const int kind = i % 4;
      const size_t at = 22 + rng() % (conn_end - 22);
      if (kind == 0) t[at] = uint8_t(rng());
      else if (kind == 1) t[at] = uint8_t(t[at] + (rng() % 2 ? 1 : -1));
      else if (kind == 2) std::swap(t[at], t[22 + rng() % (conn_end - 22)]);
      else t[at] ^= uint8_t(1u << (rng() % 8));
      fix_crc(t);
      auto d = decode(t);
      if (!d.ok()) {
        ++errors;
        EXPECT_FALSE(d.status().message.empty());
        continue;
      }
      ++valid;
      EXPECT_TRUE(conn::build_edge_table(d.value()).ok());
    }
  }
  std::printf("[forged] %d rejected, %d decoded to valid manifolds\n", errors, valid);
  EXPECT_GT(errors, valid);
}

// The forward decoder checks fans and hole corners as it attaches faces
// and leaves only edges between old vertices to a final pass; the full manifold check is the
// oracle: every forged connectivity section that decodes must pass it.
TEST(Corrupt, ForwardDecoderChecksAreAsStrictAsTheFullManifoldCheck) {
  std::mt19937 rng(61);
  std::vector<Mesh> meshes = samples();
  meshes.push_back(qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::torus_grid(9, 8), 0.2), 0.5)));
  meshes.push_back(qt::relabel(rng, qt::random_growth(rng, 6, 60)));
  meshes.push_back(qt::relabel(rng, qt::random_voxels(rng, 4, 0.5)));
  int decoded = 0, rejected = 0, two_fans = 0, two_holes = 0, repeated = 0;
  for (const Mesh& m : meshes) {
    for (ResidualCoding residuals : {ResidualCoding::kAdaptive, ResidualCoding::kTables}) {
      EncodeOptions o;
      o.residual_coding = residuals;  // the same connectivity either way: forged twice as often
      auto e = encode(m, o);
      ASSERT_TRUE(e.ok());
      auto c = read_container(e.value());
      ASSERT_TRUE(c.ok());
      std::vector<Section> sections = c.value().sections;
      const std::vector<uint8_t> conn(sections[0].bytes.begin(), sections[0].bytes.end());
      for (int i = 0; i < 1500; ++i) {
        const std::vector<uint8_t> t = qt::forge(rng, conn, i);
        sections[0].bytes = t;
        auto d = decode(write_container(sections, c.value().major, c.value().minor));
        if (!d.ok()) {
          ++rejected;
          const std::string& why = d.status().message;
          two_fans += why.find("two fans") != std::string::npos;
          two_holes += why.find("two holes") != std::string::npos;
          repeated += why.find("occurs twice") != std::string::npos;
          continue;
        }
        ++decoded;
        const Mesh& dm = d.value();
        const bool quads = dm.face_count() * 4 == dm.face_indices.size();
        const geom::Topology topo(uint32_t(dm.vertex_count()), dm.face_indices,
                                  quads ? std::span<const uint32_t>{} : std::span<const uint32_t>(dm.face_offsets));
        const auto bad = geom::check_manifold(topo);
        EXPECT_FALSE(bad.has_value()) << bad.value_or("");
        EXPECT_TRUE(analyze(dm).codec_ready);
      }
    }
  }
  std::printf("[forged] forward checks: %d rejected (%d two fans, %d two holes, %d repeated edges), %d decoded, all manifold\n",
              rejected, two_fans, two_holes, repeated, decoded);
  EXPECT_GT(rejected, 10000);
  EXPECT_GT(decoded, 0);
}

// A pinched torus (a tube whose two ends are fans around one apex vertex) is a closed surface
// whose apex has two fans. With the Edge Table's fan check skipped, the forward coder still
// cannot code it: nothing non-manifold gets through.
TEST(Corrupt, APinchedTorusCannotGetThroughTheForwardCoder) {
  // The conquest closes one fan before it reaches the other, and the second fan's first face
  // then needs the apex where it is no longer on the boundary (a target or a pin): the
  // encoder refuses, as a decoder would. Were both fans open at once, the fan count would tell.
  int streams = 0, refused = 0;
  for (uint32_t k = 3; k <= 12; ++k)
    for (uint32_t rings = 2; rings <= 8; ++rings) {
      auto ring = [&](uint32_t i, uint32_t j) { return 1 + i * k + j % k; };
      Mesh m;
      m.positions.resize(3 * (1 + size_t{k} * rings));
      for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = float(i % 7);
      m.face_offsets = {0};
      auto face = [&](std::initializer_list<uint32_t> f) {
        m.face_indices.insert(m.face_indices.end(), f);
        m.face_offsets.push_back(uint32_t(m.face_indices.size()));
      };
      for (uint32_t i = 0; i + 1 < rings; ++i)
        for (uint32_t j = 0; j < k; ++j) face({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)});
      for (uint32_t j = 0; j < k; ++j) face({0, ring(0, j + 1), ring(0, j)});
      for (uint32_t j = 0; j < k; ++j) face({0, ring(rings - 1, j), ring(rings - 1, j + 1)});
      ASSERT_EQ(conn::build_edge_table(m).status().code, Error::kNonManifoldVertex);
      auto table = conn::build_edge_table_without_fan_check(m);
      ASSERT_TRUE(table.ok()) << table.status().message;
      auto coded = conn::encode_forward_connectivity(table.value(), nullptr, nullptr);
      if (!coded.ok()) {
        ++refused;
        EXPECT_FALSE(coded.status().message.empty());
        continue;
      }
      ++streams;
      auto d = conn::decode_forward_connectivity(coded.value(), nullptr);
      ASSERT_FALSE(d.ok()) << k << " x " << rings;
      EXPECT_NE(d.status().message.find("two fans"), std::string::npos) << d.status().message;
    }
  std::printf("[two fans] pinched tori: %d refused by the encoder, %d streams refused by the decoder\n", refused, streams);
  EXPECT_EQ(refused + streams, 10 * 7);
}

TEST(Corrupt, HugeForgedCountsAreRejectedWithoutAllocating) {
  const uint64_t huge[] = {0xfffffffeull, 1ull << 29, 1ull << 40, ~0ull >> 1};
  for (uint64_t h : huge) {
    for (int field = 0; field < 4; ++field) {
      core::ByteWriter c;
      for (int f = 0; f < 4; ++f) c.varint(f == field ? h : 1);
      c.varint(9);  // a root header, an op count
      c.varint(0);
      auto s = with_connectivity(c.buffer(), 1);
      auto d = decode(s);
      EXPECT_FALSE(d.ok());
    }
  }
  // A geometry section that does not back the declared vertex count.
  core::ByteWriter c;
  c.varint(1000000), c.varint(0), c.varint(0), c.varint(0), c.varint(0), c.varint(0), c.varint(0);
  auto s = with_connectivity(c.buffer(), 1);
  auto d = decode(s);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code, Error::kCorrupt);
}

TEST(Corrupt, ForgedV2CountsAreBoundsNotAllocations) {
  // A v2 header may declare far more faces than its few coded bytes make: the decoder must
  // stop with an error once the data runs out, not allocate for the declared counts.
  for (uint64_t nq : {uint64_t{1} << 28, uint64_t{1} << 20, uint64_t{7}}) {
    core::ByteWriter c;
    c.varint(4), c.varint(nq), c.varint(0), c.varint(1), c.varint(4 << 1);  // V, Q, H, C, root
    c.varint(3), c.u8(0x5a), c.u8(0xa5), c.u8(0x3c);                       // 3 coded bytes
    auto d = decode(with_connectivity(c.buffer(), 4, 2));
    EXPECT_FALSE(d.ok());
  }
}

TEST(Corrupt, HeaderErrorsHaveTheirOwnCodes) {
  const auto s = encoded(qt::cube_grid(1));
  auto t = s;
  t[0] = 'X';
  EXPECT_EQ(decode(t).status().code, Error::kBadMagic);
  t = s;
  t[4] = uint8_t(kFormatMajor + 1);  // a major version from the future
  EXPECT_EQ(decode(t).status().code, Error::kUnsupportedVersion);
  t[4] = 0;
  EXPECT_EQ(decode(t).status().code, Error::kUnsupportedVersion);
  for (uint8_t development : {2, 3, 5, 6, 7}) {  // never released: refused by name
    t[4] = development;
    const auto d = decode(t);
    EXPECT_EQ(d.status().code, Error::kUnsupportedVersion);
    EXPECT_NE(d.status().message.find("development version"), std::string::npos) << d.status().message;
  }
  t = s;
  t.back() ^= 1;
  EXPECT_EQ(decode(t).status().code, Error::kChecksumMismatch);
  t = s;
  t.push_back(0);
  EXPECT_EQ(decode(t).status().code, Error::kCorrupt);  // trailing byte
  t = s;
  t[6] = 1;  // unknown flag
  EXPECT_EQ(decode(t).status().code, Error::kCorrupt);
}
