// Messy input coded exactly (a repair section, docs/FORMAT.md): non-manifold edges and
// vertices, faces turned the wrong way, Moebius bands, duplicate and degenerate faces, with
// attributes and metadata; strict mode refuses; hostile repair sections never crash.
#include <gtest/gtest.h>

#include <random>

#include "stream/container.h"
#include "forge.h"
#include "quadzip/io.h"
#include "random_meshes.h"
#include "repair/make_manifold.h"
#include "stream/messy_testing.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// These tests are about the repair section: messy input goes that way while one lives
// (encode() would otherwise code some of these small meshes as face lists, test_face_list.cpp).
struct ForceRepair {
  ForceRepair() { stream::choose_messy_coding_for_testing(stream::MessyCoding::kRepair); }
  ~ForceRepair() { stream::choose_messy_coding_for_testing(stream::MessyCoding::kSmaller); }
};

void expect_exact(const Mesh& m, const std::string& what, uint32_t bits = 0) {
  EncodeOptions opt;
  opt.quantization_bits = bits;
  EncodeReport rep;
  auto e = encode(m, opt, &rep);
  ASSERT_TRUE(e.ok()) << what << ": " << e.status().message;
  EXPECT_EQ(rep.format, kFormatMajor) << what;
  EXPECT_TRUE(rep.repaired) << what;
  EXPECT_FALSE(rep.repair_reason.empty()) << what;
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok()) << what << ": " << d.status().message;
  const auto diff = io::compare_roundtrip(m, d.value(), rep, bits ? rep.max_error * 1.0001 + 1e-6 : 0);
  EXPECT_FALSE(diff.has_value()) << what << ": " << *diff;
  EXPECT_EQ(d.value().vertex_count(), m.vertex_count()) << what;
  auto info = inspect(e.value());
  ASSERT_TRUE(info.ok()) << what;
  EXPECT_EQ(info.value().format_major, kFormatMajor);
  EXPECT_TRUE(info.value().repaired);
  EXPECT_EQ(info.value().faces, m.face_count()) << what;
  EXPECT_EQ(info.value().vertices, m.vertex_count()) << what;
  EXPECT_EQ(info.value().repair_merges, rep.repair_merges);
  EXPECT_EQ(info.value().repair_flips, rep.repair_flips);
  EXPECT_EQ(info.value().repair_stored_faces, rep.repair_stored_faces);
}

// A clean mesh made messy in the ways real files are: faces reversed, duplicated, a face
// repeating a vertex, two sheets glued at a vertex or along an edge.
Mesh make_messy(std::mt19937& rng, Mesh m, int kind) {
  const size_t nf = m.face_count();
  Mesh out;
  out.positions = m.positions;
  out.face_offsets.push_back(0);
  for (size_t f = 0; f < nf; ++f) {
    std::vector<uint32_t> c(m.face(f).begin(), m.face(f).end());
    const uint32_t r = rng() % 16;
    if ((kind & 1) && r == 0) std::reverse(c.begin(), c.end());    // turned
    out.add_face(c);
    if ((kind & 2) && r == 1) out.add_face(c);                      // duplicate (a pillow, or an edge with 4 faces)
    if ((kind & 4) && r == 2 && c.size() == 4) {                    // a vertex twice
      c[2] = c[0];
      out.add_face(c);
    }
  }
  if (kind & 8) {
    // A second copy of the mesh glued at one vertex (a non-manifold vertex) and, if there is a
    // shared edge, along it (a non-manifold edge).
    const uint32_t nv = uint32_t(out.vertex_count());
    out.positions.insert(out.positions.end(), m.positions.begin(), m.positions.end());
    for (size_t f = 0; f < nf; ++f) {
      std::vector<uint32_t> c;
      for (uint32_t v : m.face(f)) c.push_back(v == 0 || (kind & 16 && v == m.face(0)[1]) ? v : v + nv);
      out.add_face(c);
    }
  }
  return out;
}

}  // namespace

TEST(Repair, MessyMeshesComeBackExactly) {
  const ForceRepair repair_section;
  std::mt19937 rng(21);
  int messy = 0;
  for (int i = 0; i < 60; ++i) {
    Mesh clean = i % 3 == 0 ? qt::torus_grid(4 + i % 4, 3 + i % 3)
                            : qt::split_quads(rng, qt::delete_faces(rng, qt::cube_grid(2 + i % 3), 0.1), 0.3);
    const int kind = 1 + i % 31;
    const Mesh m = make_messy(rng, qt::relabel(rng, clean), kind);
    EncodeOptions strict;
    strict.repair = false;
    if (encode(m, strict).ok()) continue;  // the mutations happened not to make it messy
    ++messy;
    expect_exact(m, "mesh " + std::to_string(i) + " kind " + std::to_string(kind));
    if (i % 4 == 0) expect_exact(m, "quantized mesh " + std::to_string(i), 12);
  }
  EXPECT_GE(messy, 50);
}

TEST(Repair, MoebiusBandAndBowtiesAndShortFaces) {
  const ForceRepair repair_section;
  // A Moebius band of 6 quads: no orientation works; one edge is cut.
  Mesh band;
  const int n = 6;
  for (int i = 0; i < n; ++i)
    for (int s : {0, 1}) band.positions.insert(band.positions.end(), {float(i), float(s), float(i % 3)});
  for (int i = 0; i < n; ++i) {
    const uint32_t a = 2 * i, b = 2 * i + 1;
    const uint32_t c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;  // the twist
    band.add_face(std::vector<uint32_t>{a, c, d, b});
  }
  expect_exact(band, "moebius");
  // Two triangles touching at one vertex only, then a fan of 5 triangles whose edges all
  // carry a third face; a face of 2 corners and one of none (API input).
  Mesh bowtie;
  bowtie.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  bowtie.add_face(std::vector<uint32_t>{0, 1, 2});
  bowtie.add_face(std::vector<uint32_t>{0, 3, 4});
  expect_exact(bowtie, "bowtie");
  Mesh shorts = bowtie;
  shorts.add_face(std::vector<uint32_t>{1, 3});
  shorts.add_face(std::vector<uint32_t>{});
  shorts.add_face(std::vector<uint32_t>{2, 2, 2, 2});
  expect_exact(shorts, "short faces");
}

TEST(Repair, AttributesAndMetadataFollowTheRestoredMesh) {
  const ForceRepair repair_section;
  std::mt19937 rng(22);
  Mesh m = make_messy(rng, qt::torus_grid(6, 5), 1 | 2 | 8 | 16);
  for (size_t c = 0; c < m.face_indices.size(); ++c) {
    m.texcoord_indices.push_back(uint32_t(c % 50));
    m.normal_indices.push_back(c % 7 == 0 ? kNoAttribute : m.face_indices[c]);
  }
  for (int i = 0; i < 50; ++i) m.texcoords.insert(m.texcoords.end(), {float(i) / 50, float(i % 7) / 7});
  for (size_t v = 0; v < m.vertex_count(); ++v) m.normals.insert(m.normals.end(), {0, 0, 1});
  m.face_tags = {{"a", "", "red", ""}, {"b", "g", "blue", "1"}};
  for (size_t f = 0; f < m.face_count(); ++f) m.face_tag_indices.push_back(f % 9 < 5 ? 0 : 1);
  m.material_libraries = {"m.mtl"};
  expect_exact(m, "attributes");
  expect_exact(m, "attributes quantized", 14);
}

TEST(Repair, StrictModeNamesTheFirstProblem) {
  const ForceRepair repair_section;
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  m.add_face(std::vector<uint32_t>{0, 1, 2, 3});
  m.add_face(std::vector<uint32_t>{0, 2, 3});
  EncodeOptions strict;
  strict.repair = false;
  auto e = encode(m, strict);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code, Error::kInconsistentOrientation);
  EXPECT_EQ(e.status().face, 1);
  // The advice is a field of its own (tools print it; repair_reason quotes the message alone).
  EXPECT_EQ(e.status().hint, "re-orient the faces consistently");
  EXPECT_EQ(e.status().message.find("re-orient"), std::string::npos);
  EncodeReport messy;
  ASSERT_TRUE(encode(m, {}, &messy).ok());
  EXPECT_EQ(messy.repair_reason, e.status().message);
  EXPECT_EQ(messy.repair_face, 1);
  // The thesis's stream never repairs (only format 13 carries a repair section).
  EncodeOptions thesis;
  thesis.format = kThesisFormat;
  EXPECT_FALSE(encode(m, thesis).ok());
  // A bad index is an error either way.
  m.add_face(std::vector<uint32_t>{0, 1, 9});
  auto bad = encode(m);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code, Error::kBadIndex);
}

TEST(Repair, ForgedRepairSectionsNeverCrash) {
  const ForceRepair repair_section;
  std::mt19937 rng(23);
  const Mesh m = make_messy(rng, qt::torus_grid(5, 4), 1 | 2 | 4 | 8);
  auto e = encode(m);
  ASSERT_TRUE(e.ok());
  auto c = read_container(e.value());
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.value().major, kFormatMajor);
  ASSERT_EQ(c.value().sections.size(), 3u);
  const std::vector<uint8_t> conn(c.value().sections[0].bytes.begin(), c.value().sections[0].bytes.end());
  const std::vector<uint8_t> geo(c.value().sections[1].bytes.begin(), c.value().sections[1].bytes.end());
  const std::vector<uint8_t> edits(c.value().sections[2].bytes.begin(), c.value().sections[2].bytes.end());
  const int rejected = qt::forged_sweep(rng, e.value(), SectionId::kRepair, 3000, [](const Mesh& dm, const auto&) {
    ASSERT_EQ(dm.face_offsets.back(), dm.face_indices.size());
    for (uint32_t v : dm.face_indices) ASSERT_LT(v, dm.vertex_count());
  });
  EXPECT_GT(rejected, 1000);
  // A thesis stream with a repair section is corrupt.
  const Section missing[] = {{uint8_t(SectionId::kConnectivity), conn}, {uint8_t(SectionId::kGeometry), geo}};
  const Section extra[] = {{uint8_t(SectionId::kConnectivity), conn}, {uint8_t(SectionId::kGeometry), geo},
                           {uint8_t(SectionId::kRepair), edits}};
  EXPECT_FALSE(decode(write_container(extra, kThesisFormat, 0)).ok());
  // The repair section is optional (without it the stream is the manifold pieces),
  // but at most one, right after the geometry.
  EXPECT_TRUE(decode(write_container(extra, kFormatMajor, 0)).ok());
  const auto pieces = decode(write_container(missing, kFormatMajor, 0));
  ASSERT_TRUE(pieces.ok());
  EXPECT_GT(pieces.value().vertex_count(), m.vertex_count());  // the copies, not merged back
  const Section twice[] = {{uint8_t(SectionId::kConnectivity), conn}, {uint8_t(SectionId::kGeometry), geo},
                           {uint8_t(SectionId::kRepair), edits}, {uint8_t(SectionId::kRepair), edits}};
  EXPECT_FALSE(decode(write_container(twice, kFormatMajor, 0)).ok());
  const Section swapped[] = {{uint8_t(SectionId::kConnectivity), conn}, {uint8_t(SectionId::kRepair), edits},
                             {uint8_t(SectionId::kGeometry), geo}};
  EXPECT_FALSE(decode(write_container(swapped, kFormatMajor, 0)).ok());
  // Every truncation of the whole file is rejected.
  for (size_t n = 0; n < e.value().size(); ++n)
    EXPECT_FALSE(decode(std::span<const uint8_t>(e.value().data(), n)).ok()) << n;
}

// The edits themselves (FORMAT.md 10): turned faces and copies cost bits per face and vertex,
// come back as written, and forged counts are corrupt.
TEST(Repair, TurnedFacesAndCopiesCostBitsAndComeBack) {
  const Mesh pieces = qt::torus_grid(20, 20);  // 400 faces, 400 vertices
  const uint32_t nf = uint32_t(pieces.face_count()), nv = uint32_t(pieces.vertex_count());
  repair::Edits e;
  for (uint32_t f = 40; f < 240; ++f) e.flips.push_back(f);  // a patch, as exporters leave them
  for (uint32_t v = 300; v < 310; ++v) e.merges.push_back({v, v - 300});
  const std::vector<uint8_t> bytes = repair::write_edits(e, nf, nv);
  // 200 varint gaps were 200 bytes, and 10 copies with targets 20 more.
  EXPECT_LT(bytes.size(), 40u);
  Mesh m = pieces;
  repair::Edits back;
  ASSERT_FALSE(repair::apply_edits(bytes, m, &back).has_value());
  EXPECT_EQ(back.flips, e.flips);
  EXPECT_EQ(back.merges, e.merges);
  EXPECT_EQ(m.vertex_count(), nv - 10);
  EXPECT_EQ(m.face(40)[1], pieces.face(40)[3]);  // turned: first corner kept, the others backwards
  // Counts that disagree with the bits, or that the mesh cannot have, are corrupt.
  for (int field = 0; field < 2; ++field)
    for (int delta : {-1, 1}) {
      std::vector<uint8_t> forged = bytes;
      forged[size_t(field)] = uint8_t(int(forged[size_t(field)]) + delta);  // both counts are one-byte varints
      Mesh f = pieces;
      const auto s = repair::apply_edits(forged, f);
      ASSERT_TRUE(s.has_value()) << field << " " << delta;
      EXPECT_EQ(s->code, Error::kCorrupt) << field << " " << delta << ": " << s->message;
    }
  std::vector<uint8_t> too_many = bytes;
  too_many[1] = 0x7f;  // 127 copies of 400 vertices: the bits say 10
  Mesh f = pieces;
  ASSERT_TRUE(repair::apply_edits(too_many, f).has_value());
  // Truncated counts are errors; a range-coded tail cut short (the container's CRC catches
  // that in a file) decodes to an error or to edits within the mesh, never a crash.
  for (size_t n = 0; n < bytes.size(); ++n) {
    Mesh t = pieces;
    const bool failed = repair::apply_edits(std::span<const uint8_t>(bytes.data(), n), t).has_value();
    if (n < 4) EXPECT_TRUE(failed) << n;
    if (!failed)
      for (uint32_t v : t.face_indices) ASSERT_LT(v, t.vertex_count()) << n;
  }
}

// A double-sided model (every face again, turned, some right after it and the rest in a block
// at the end, as exporters write them) is its single-sided mesh plus a few bits per face.
TEST(Repair, DoubleSidedModelsRepeatTheirFaces) {
  const ForceRepair repair_section;
  std::mt19937 rng(31);
  const Mesh one = qt::relabel(rng, qt::split_quads(rng, qt::torus_grid(14, 11), 0.3));
  Mesh two;
  two.positions = one.positions;
  std::vector<std::vector<uint32_t>> later;
  for (size_t f = 0; f < one.face_count(); ++f) {
    std::vector<uint32_t> c(one.face(f).begin(), one.face(f).end());
    two.add_face(c);
    std::reverse(c.begin(), c.end());
    if (f % 3 == 0) two.add_face(c); else later.push_back(c);
  }
  for (const auto& c : later) two.add_face(c);
  expect_exact(two, "double-sided");
  expect_exact(two, "double-sided, 14 bits", 14);
  EncodeReport single, doubled;
  const auto a = encode(one, {}, &single), b = encode(two, {}, &doubled);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(doubled.repair_repeated_faces, one.face_count());
  EXPECT_EQ(doubled.repair_stored_faces, 0u);
  EXPECT_LT(8 * (b.value().size() - a.value().size()), 4 * one.face_count()) << a.value().size() << " -> " << b.value().size();
  auto info = inspect(b.value());
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info.value().repair_repeated_faces, one.face_count());
}

// More repeats of a face than the section may carry (64 per decoded face, FORMAT.md 10): the
// rest are stored faces, and the stream decodes (the encoder wrote one its decoder refused).
TEST(Repair, ManyRepeatsOfOneFaceComeBack) {
  const ForceRepair repair_section;
  std::mt19937 rng(5);
  Mesh m = qt::relabel(rng, qt::torus_grid(5, 4));
  const std::vector<uint32_t> first(m.face(0).begin(), m.face(0).end());
  for (int i = 0; i < 3000; ++i) m.add_face(first);
  expect_exact(m, "a quad 3,000 times");
  expect_exact(m, "a quad 3,000 times, 14 bits", 14);
  Mesh tri;
  tri.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (int i = 0; i < 5000; ++i) tri.add_face(std::vector<uint32_t>{0, 1, 2});
  expect_exact(tri, "a triangle 5,000 times");
}
