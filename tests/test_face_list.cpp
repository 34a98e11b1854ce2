// The face list (docs/FORMAT.md 14): messy input coded as its faces as they are. Soups come back
// with the input's own vertex and face order, bit for bit; encode() picks it only where it is
// smaller than manifold pieces plus edits; forged face lists never crash or over-allocate.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "connectivity/face_list.h"
#include "core/byte_io.h"
#include "forge.h"
#include "quadzip/io.h"
#include "random_meshes.h"
#include "stream/container.h"
#include "stream/messy_testing.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

struct ForceMessy {
  explicit ForceMessy(stream::MessyCoding c) { stream::choose_messy_coding_for_testing(c); }
  ~ForceMessy() { stream::choose_messy_coding_for_testing(stream::MessyCoding::kSmaller); }
};

// Tetrahedra of an n^3 grid of cubes (6 per cube) written as 4-corner faces, as the corpus's
// igl_cube_40k: every triangle of the tets' faces is shared by two tets, every grid edge by many.
Mesh tet_soup(uint32_t n) {
  Mesh m;
  auto id = [&](uint32_t i, uint32_t j, uint32_t k) { return (i * (n + 1) + j) * (n + 1) + k; };
  for (uint32_t i = 0; i <= n; ++i)
    for (uint32_t j = 0; j <= n; ++j)
      for (uint32_t k = 0; k <= n; ++k) m.positions.insert(m.positions.end(), {-0.05f * float(i), -0.05f * float(j), -0.05f * float(k)});
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t j = 0; j < n; ++j)
      for (uint32_t k = 0; k < n; ++k) {
        const uint32_t c[8] = {id(i, j, k),         id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                               id(i, j, k + 1),     id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        const int tets[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
        for (const auto& t : tets) m.add_face(std::vector<uint32_t>{c[t[0]], c[t[1]], c[t[2]], c[t[3]]});
      }
  return m;
}

// Random faces of 1 to 9 corners over random vertices, repeats and all: no structure at all.
Mesh random_soup(std::mt19937& rng, uint32_t nv, uint32_t nf) {
  Mesh m;
  for (uint32_t v = 0; v < 3 * nv; ++v) m.positions.push_back(float(rng() % 1000) * 0.25f);
  for (uint32_t f = 0; f < nf; ++f) {
    std::vector<uint32_t> c(1 + rng() % 9);
    for (uint32_t& x : c) x = rng() % 4 < 3 && f ? m.face_indices[rng() % m.face_indices.size()] : rng() % nv;
    m.add_face(c);
  }
  return m;
}

void expect_same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), 4 * a.size()), 0);
}

}  // namespace

TEST(FaceList, SectionRoundTripsAnyFaces) {
  std::mt19937 rng(606);
  for (int i = 0; i < 40; ++i) {
    const Mesh m = i % 2 ? random_soup(rng, 1 + rng() % 300, rng() % 400) : tet_soup(1 + i % 5);
    const std::vector<uint8_t> s = conn::encode_face_list(m);
    auto d = conn::decode_face_list(s);
    ASSERT_TRUE(d.ok()) << i << ": " << d.status().message;
    EXPECT_EQ(d.value().vertex_count, m.vertex_count()) << i;
    EXPECT_EQ(d.value().corners, m.face_indices) << i;
    std::vector<uint32_t> offsets = m.face_offsets;
    if (offsets.empty()) offsets.push_back(0);
    EXPECT_EQ(d.value().offsets, offsets) << i;
  }
  // A regular soup costs under half a bit per corner (the lag finds the period: 6 tets a cube).
  const Mesh tets = tet_soup(12);
  EXPECT_LT(8 * conn::encode_face_list(tets).size(), tets.face_indices.size() / 2);
  // One so regular that its coded bytes would hold more than 64 corners each is padded (the
  // decoder's bound on what a byte may claim) and still decodes.
  Mesh strip;
  for (uint32_t v = 0; v < 3 * 5000; ++v) strip.positions.push_back(float(v));
  for (uint32_t f = 0; f + 2 < 5000; ++f) strip.add_face(std::vector<uint32_t>{f, f + 1, f + 2});
  const std::vector<uint8_t> padded = conn::encode_face_list(strip);
  EXPECT_GE(64 * padded.size(), strip.face_indices.size());
  auto back = conn::decode_face_list(padded);
  ASSERT_TRUE(back.ok()) << back.status().message;
  EXPECT_EQ(back.value().corners, strip.face_indices);
}

// Forced either way, a soup comes back exactly; the face list keeps the input's vertex and
// face order (no renumbering at all) and -0 coordinates; by default encode() keeps the smaller.
TEST(FaceList, SoupsComeBackInTheirOwnOrder) {
  std::mt19937 rng(607);
  const std::vector<Mesh> soups = {tet_soup(6), random_soup(rng, 200, 300)};
  for (size_t i = 0; i < soups.size(); ++i) {
    const Mesh& m = soups[i];
    for (uint32_t bits : {0u, 12u}) {
      SCOPED_TRACE(std::to_string(i) + " at " + std::to_string(bits) + " bits");
      EncodeOptions opt;
      opt.quantization_bits = bits;
      std::vector<uint8_t> list, pieces, chosen;
      {
        const ForceMessy force(stream::MessyCoding::kFaceList);
        EncodeReport rep;
        auto e = encode(m, opt, &rep);
        ASSERT_TRUE(e.ok()) << e.status().message;
        EXPECT_TRUE(rep.face_list);
        EXPECT_FALSE(rep.repaired);
        EXPECT_FALSE(rep.repair_reason.empty());
        list = e.value();
        auto d = decode(list);
        ASSERT_TRUE(d.ok()) << d.status().message;
        EXPECT_EQ(d.value().face_indices, m.face_indices);
        EXPECT_EQ(d.value().face_offsets, m.face_offsets);
        if (bits == 0) expect_same_bits(d.value().positions, m.positions);
        const auto diff = io::compare_roundtrip(m, d.value(), rep, bits ? rep.max_error * 1.0001 + 1e-6 : 0);
        EXPECT_FALSE(diff.has_value()) << *diff;
        auto info = inspect(list);
        ASSERT_TRUE(info.ok());
        EXPECT_TRUE(info.value().face_list);
        EXPECT_EQ(info.value().faces, m.face_count());
      }
      {
        const ForceMessy force(stream::MessyCoding::kRepair);
        auto e = encode(m, opt);
        ASSERT_TRUE(e.ok()) << e.status().message;
        pieces = e.value();
      }
      auto e = encode(m, opt);
      ASSERT_TRUE(e.ok());
      EXPECT_EQ(e.value().size(), std::min(list.size(), pieces.size()));
    }
  }
  // The tets are far smaller as a face list (the corpus's: 24 KB against 646 KB).
  EncodeReport rep;
  ASSERT_TRUE(encode(soups[0], {}, &rep).ok());
  EXPECT_TRUE(rep.face_list);
}

TEST(FaceList, ForgedFaceListsNeverCrash) {
  const Mesh m = tet_soup(3);
  EncodeOptions opt;
  const ForceMessy force(stream::MessyCoding::kFaceList);
  auto e = encode(m, opt);
  ASSERT_TRUE(e.ok());
  std::mt19937 rng(608);
  const int rejected = qt::forged_sweep(rng, e.value(), SectionId::kFaceList, 3000, [](const Mesh& dm, const auto&) {
    ASSERT_EQ(dm.face_offsets.back(), dm.face_indices.size());
    for (uint32_t v : dm.face_indices) ASSERT_LT(v, dm.vertex_count());
  });
  EXPECT_GT(rejected, 1000);
  for (size_t n = 0; n < e.value().size(); ++n)
    EXPECT_FALSE(decode(std::span<const uint8_t>(e.value().data(), n)).ok()) << n;
  // Huge declared counts over a few bytes are refused before anything is allocated for them.
  core::ByteWriter w;
  w.varint(1000), w.varint(uint64_t{1} << 40), w.u8(1), w.u8(0);
  EXPECT_FALSE(conn::decode_face_list(w.buffer()).ok());
  core::ByteWriter big;
  big.varint(uint64_t{1} << 33), big.varint(1), big.u8(1);
  EXPECT_FALSE(conn::decode_face_list(big.buffer()).ok());
  core::ByteWriter lag;
  lag.varint(3), lag.varint(1), lag.u8(17);
  EXPECT_FALSE(conn::decode_face_list(lag.buffer()).ok());
  // A face list is followed by its geometry and nothing else.
  auto c = read_container(e.value());
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.value().sections.size(), 2u);
  const Section extra[] = {c.value().sections[0], c.value().sections[1], {uint8_t(SectionId::kRepair), {}}};
  EXPECT_FALSE(decode(write_container(extra, kFormatMajor, 0)).ok());
  const Section alone[] = {c.value().sections[0]};
  EXPECT_FALSE(decode(write_container(alone, kFormatMajor, 0)).ok());
}

// Faces that repeat earlier ones (double-sided soups: each face again, turned, next to it or a
// block later) cost a few bits each, not their corners, and come back in place.
TEST(FaceList, RepeatedFacesCostBitsNotCorners) {
  const Mesh soup = tet_soup(7);
  Mesh twice;
  twice.positions = soup.positions;
  for (size_t f = 0; f < soup.face_count(); ++f) {
    std::vector<uint32_t> c(soup.face(f).begin(), soup.face(f).end());
    twice.add_face(c);
    if (f % 2 && c.size() >= 3) {  // half turned right after, from another corner
      std::reverse(c.begin(), c.end());
      std::rotate(c.begin(), c.begin() + 1, c.end());
      twice.add_face(c);
    }
  }
  for (size_t f = 0; f < soup.face_count(); f += 2) twice.add_face(std::vector<uint32_t>(soup.face(f).begin(), soup.face(f).end()));
  const std::vector<uint8_t> once = conn::encode_face_list(soup), both = conn::encode_face_list(twice);
  const size_t repeats = twice.face_count() - soup.face_count();
  EXPECT_LT(8 * (both.size() - once.size()), 3 * repeats) << once.size() << " -> " << both.size();
  auto d = conn::decode_face_list(both);
  ASSERT_TRUE(d.ok()) << d.status().message;
  EXPECT_EQ(d.value().corners, twice.face_indices);
  EXPECT_EQ(d.value().offsets, twice.face_offsets);
}
