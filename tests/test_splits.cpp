// Split vertices (docs/FORMAT.md 15): meshes whose vertices repeat positions (a vertex per face,
// as flat-shaded exports and STL conversions write them, or per seam) are coded welded, smaller,
// and come back exactly: the same faces over as many vertices, attributes and colours too.
#include <gtest/gtest.h>

#include <random>

#include "core/byte_io.h"
#include "forge.h"
#include "quadzip/io.h"
#include "random_meshes.h"
#include "repair/splits.h"
#include "stream/container.h"
#include "stream/messy_testing.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// Every face gets vertices of its own (copies of the shared ones), as a flat-shaded export:
// with `seam_only`, only the vertices on one row of the grid are split (a UV seam).
Mesh unweld(const Mesh& m, bool seam_only = false) {
  Mesh out;
  out.face_offsets.push_back(0);
  std::vector<uint32_t> copy_of(m.vertex_count(), UINT32_MAX);
  for (size_t f = 0; f < m.face_count(); ++f) {
    std::vector<uint32_t> c;
    for (uint32_t v : m.face(f)) {
      const bool split = !seam_only || (v % 7 == 0 && f % 2 == 0);
      if (split || copy_of[v] == UINT32_MAX) {
        const uint32_t id = uint32_t(out.vertex_count());
        out.positions.insert(out.positions.end(), m.positions.begin() + 3 * v, m.positions.begin() + 3 * v + 3);
        if (!split) copy_of[v] = id;
        c.push_back(id);
      } else {
        c.push_back(copy_of[v]);
      }
    }
    out.add_face(c);
  }
  return out;
}

struct Coded {
  std::vector<uint8_t> bytes;
  EncodeReport report;
};

Coded encode_with(const Mesh& m, uint32_t bits, bool weld = true) {
  // Forcing a messy coding turns welding off (the baseline).
  if (!weld) stream::choose_messy_coding_for_testing(stream::MessyCoding::kRepair);
  EncodeOptions opt;
  opt.quantization_bits = bits;
  Coded c;
  auto e = encode(m, opt, &c.report);
  stream::choose_messy_coding_for_testing(stream::MessyCoding::kSmaller);
  EXPECT_TRUE(e.ok()) << e.status().message;
  if (e.ok()) c.bytes = std::move(e.value());
  return c;
}

void expect_exact(const Mesh& m, const Coded& c, uint32_t bits, const std::string& what) {
  auto d = decode(c.bytes);
  ASSERT_TRUE(d.ok()) << what << ": " << d.status().message;
  EXPECT_EQ(d.value().vertex_count(), m.vertex_count()) << what;
  const auto diff = io::compare_roundtrip(m, d.value(), c.report, bits ? c.report.max_error * 1.0001 + 1e-6 : 0);
  EXPECT_FALSE(diff.has_value()) << what << ": " << *diff;
  auto info = inspect(c.bytes);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info.value().split_copies, c.report.split_copies) << what;
  EXPECT_EQ(info.value().vertices, m.vertex_count()) << what;
}

}  // namespace

TEST(Splits, FlatShadedAndSeamedMeshesComeBackExactlyAndSmaller) {
  std::mt19937 rng(70);
  const std::vector<std::pair<std::string, Mesh>> meshes = {
      {"flat torus", unweld(qt::torus_grid(24, 16))},
      {"flat triangles", unweld(qt::split_quads(rng, qt::torus_grid(20, 14), 1.0))},
      {"seamed torus", unweld(qt::torus_grid(30, 20), true)},
      {"flat open grid", unweld(qt::delete_faces(rng, qt::plane_grid(18, 12), 0.1))}};
  for (const auto& [what, m] : meshes)
    for (uint32_t bits : {0u, 14u}) {
      SCOPED_TRACE(what + " at " + std::to_string(bits) + " bits");
      const Coded welded = encode_with(m, bits), plain = encode_with(m, bits, false);
      EXPECT_GT(welded.report.split_copies, 0u);
      EXPECT_EQ(plain.report.split_copies, 0u);
      EXPECT_LT(2 * welded.bytes.size(), plain.bytes.size());  // at least half off
      expect_exact(m, welded, bits, what);
      expect_exact(m, plain, bits, what);
    }
}

// Attributes and colours follow the split vertices (they are coded on the input mesh).
TEST(Splits, AttributesAndColoursFollowTheCopies) {
  Mesh m = unweld(qt::torus_grid(12, 9));
  for (size_t v = 0; v < m.vertex_count(); ++v) m.colors.insert(m.colors.end(), {float(v % 256), 7.0f, float(v % 5)});
  for (size_t c = 0; c < m.face_indices.size(); ++c) {
    m.texcoords.insert(m.texcoords.end(), {float(c % 13) / 13.0f, float(c % 11) / 11.0f});
    m.texcoord_indices.push_back(uint32_t(c));
  }
  const Coded c = encode_with(m, 0);
  EXPECT_GT(c.report.split_copies, 0u);
  expect_exact(m, c, 0, "attributes");
}

TEST(Splits, WeldOnlyWhereVerticesRepeat) {
  EXPECT_FALSE(repair::weld(qt::torus_grid(10, 10)).has_value());
  const Mesh flat = unweld(qt::torus_grid(10, 10));
  auto w = repair::weld(flat);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->mesh.vertex_count(), 100u);
  EXPECT_EQ(w->mesh.face_indices.size(), flat.face_indices.size());
}

TEST(Splits, ForgedSplitSectionsNeverCrash) {
  const Mesh m = unweld(qt::torus_grid(8, 6), true);
  const Coded c = encode_with(m, 0);
  ASSERT_GT(c.report.split_copies, 0u);
  std::mt19937 rng(71);
  const int rejected = qt::forged_sweep(rng, c.bytes, SectionId::kSplits, 2000, [](const Mesh& dm, const auto&) {
    ASSERT_EQ(dm.face_offsets.back(), dm.face_indices.size());
    for (uint32_t v : dm.face_indices) ASSERT_LT(v, dm.vertex_count());
  });
  EXPECT_GT(rejected, 500);
  for (size_t n = 0; n < c.bytes.size(); ++n)
    EXPECT_FALSE(decode(std::span<const uint8_t>(c.bytes.data(), n)).ok()) << n;
  // More copies declared than corners: refused before any allocation.
  Mesh welded = qt::torus_grid(3, 3);
  core::ByteWriter w;
  w.varint(1000);
  EXPECT_TRUE(repair::apply_splits(w.buffer(), welded).has_value());
}
