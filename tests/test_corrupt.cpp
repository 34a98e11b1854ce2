// Hostile streams: every truncation, random byte changes, forged sections with a valid CRC,
// huge counts. Each must give an error or an exact/valid mesh, never a crash or a hang.
#include <gtest/gtest.h>

#include <random>

#include "connectivity/edge_table.h"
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
          // triangles with holes, shuffled: format 6's two-way split targets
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
