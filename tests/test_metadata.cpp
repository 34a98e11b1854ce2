// OBJ metadata (docs/FORMAT.md section 9): `mtllib` lines and the object / group / material /
// smoothing group of every face survive the codec and the OBJ writer; bad tables are named;
// forged sections never crash.
#include <gtest/gtest.h>

#include <random>

#include "stream/container.h"
#include "forge.h"
#include "quadzip/io.h"
#include "planar_meshes.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// Gives the faces of m runs of `tags` different tags (object, group, material, smoothing),
// in blocks so that neighbouring faces usually agree, and two material libraries.
void add_tags(std::mt19937& rng, Mesh& m, uint32_t tags) {
  m.material_libraries = {"a.mtl", "lib dir/b c.mtl"};
  for (uint32_t t = 0; t < tags; ++t)
    m.face_tags.push_back({"obj" + std::to_string(t % 3), t % 2 ? "left arm" : "", "mat" + std::to_string(t),
                           t % 4 == 1 ? "off" : std::to_string(t % 4 + 1)});  // OBJ reads `s 0` as off
  uint32_t current = 0;
  for (size_t f = 0; f < m.face_count(); ++f) {
    if (rng() % 7 == 0) current = uint32_t(rng() % tags);
    m.face_tag_indices.push_back(current);
  }
}

Mesh round_trip(const Mesh& m, const EncodeOptions& opt = {}) {
  EncodeReport rep;
  auto e = encode(m, opt, &rep);
  EXPECT_TRUE(e.ok()) << e.status().message;
  if (!e.ok()) return {};
  EXPECT_EQ(e.value()[5], 3) << "minor version";
  auto d = decode(e.value());
  EXPECT_TRUE(d.ok()) << d.status().message;
  if (!d.ok()) return {};
  const auto diff = io::compare_roundtrip(m, d.value(), rep);
  EXPECT_FALSE(diff.has_value()) << *diff;
  auto info = inspect(e.value());
  EXPECT_TRUE(info.ok());
  if (info.ok()) {
    EXPECT_EQ(info.value().face_tags, m.face_tags.size());
    EXPECT_EQ(info.value().material_libraries, m.material_libraries.size());
    EXPECT_EQ(info.value().bytes_metadata, rep.bytes_metadata);
  }
  return std::move(d.value());
}

}  // namespace

TEST(Metadata, ObjTagsAreReadPerFace) {
  const std::string text =
      "mtllib scene.mtl\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
      "f 1 2 3 4\n"
      "o body\ng  torso  chest \nusemtl skin\ns 0\n"
      "f 2 5 6 3\n"
      "s 1\n"
      "f 1 2 3\n";
  auto obj = io::parse_obj(text, "t.obj");
  ASSERT_TRUE(obj.ok()) << obj.status().message;
  const Mesh& m = obj.value().mesh;
  EXPECT_TRUE(obj.value().warnings.empty()) << obj.value().warnings[0];
  ASSERT_EQ(m.material_libraries, std::vector<std::string>{"scene.mtl"});
  ASSERT_EQ(m.face_tag_indices.size(), 3u);
  ASSERT_EQ(m.face_tags.size(), 3u);
  EXPECT_EQ(m.face_tags[m.face_tag_indices[0]], (FaceTag{}));
  EXPECT_EQ(m.face_tags[m.face_tag_indices[1]], (FaceTag{"body", "torso  chest", "skin", "off"}));
  EXPECT_EQ(m.face_tags[m.face_tag_indices[2]], (FaceTag{"body", "torso  chest", "skin", "1"}));
  // Written and read back: the same tags per face.
  auto back = io::parse_obj(io::write_obj(m), "back.obj");
  ASSERT_TRUE(back.ok());
  const Mesh& b = back.value().mesh;
  EXPECT_EQ(b.material_libraries, m.material_libraries);
  for (size_t f = 0; f < 3; ++f) EXPECT_EQ(b.face_tags[b.face_tag_indices[f]], m.face_tags[m.face_tag_indices[f]]);
  // A file without tag lines has no tags at all.
  auto plain = io::parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "p.obj");
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain.value().mesh.face_tag_indices.empty());
  EXPECT_TRUE(plain.value().mesh.face_tags.empty());
}

TEST(Metadata, TagsSurviveEveryFormatAndMethod) {
  std::mt19937 rng(11);
  for (int i = 0; i < 30; ++i) {
    Mesh m = i % 2 ? qt::torus_grid(4 + i % 5, 3 + i % 4)
                   : qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::cube_grid(2 + i % 3), 0.1), 0.3));
    add_tags(rng, m, 1 + i % 6);
    for (uint32_t format : {kFormatMajor, kThesisFormat}) {
      if (format == kThesisFormat && i % 2 == 0) continue;  // the thesis's stream: quads only
      EncodeOptions opt;
      opt.format = format;
      const Mesh d = round_trip(m, opt);
      // Through the OBJ writer and reader too.
      auto back = io::parse_obj(io::write_obj(d), "back.obj");
      ASSERT_TRUE(back.ok());
      ASSERT_EQ(back.value().mesh.face_tag_indices.size(), d.face_count());
      for (size_t f = 0; f < d.face_count(); ++f)
        ASSERT_EQ(back.value().mesh.face_tags[back.value().mesh.face_tag_indices[f]], d.face_tags[d.face_tag_indices[f]]);
      EXPECT_EQ(back.value().mesh.material_libraries, m.material_libraries);
    }
  }
  // Libraries alone, and delaunay2d.
  Mesh m = qt::cube_grid(2);
  m.material_libraries = {"only.mtl"};
  round_trip(m);
  gen2d::Planar p = gen2d::grid(rng, 7, 100, 20, true, gen2d::kAll);
  Mesh planar = gen2d::to_mesh(rng, p, false, gen2d::Coords::kIntegers);
  add_tags(rng, planar, 3);
  EncodeOptions opt;
  opt.method = Method::kDelaunay2D;
  opt.allow_fallback = false;
  round_trip(planar, opt);
}

TEST(Metadata, BadTablesAreNamedAndLineBreaksCannotInjectStatements) {
  Mesh m = qt::cube_grid(1);
  m.face_tags = {{"a", "", "", ""}};
  m.face_tag_indices.assign(m.face_count(), 0);
  m.face_tag_indices[4] = 7;
  auto bad = encode(m);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().face, 4);
  EXPECT_NE(bad.status().message.find("face 5 uses face tag 8"), std::string::npos) << bad.status().message;
  m.face_tag_indices.pop_back();
  EXPECT_FALSE(encode(m).ok());
  // A name with a line break (from the API or a forged stream) stays on its line.
  Mesh n = qt::cube_grid(1);
  n.face_tags = {{"x\nv 9 9 9", "", "", ""}};
  n.face_tag_indices.assign(n.face_count(), 0);
  auto back = io::parse_obj(io::write_obj(n), "n.obj");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back.value().mesh.vertex_count(), n.vertex_count());
  EXPECT_EQ(back.value().mesh.face_tags[0].object, "x v 9 9 9");
  // Nor can a final backslash join the next line (found by fuzz_obj: the vertices after an
  // `mtllib name\` line were lost).
  Mesh b = qt::cube_grid(1);
  b.material_libraries = {"dir\\"};
  b.face_tags = {{"", "g\\", "", ""}};
  b.face_tag_indices.assign(b.face_count(), 0);
  auto reread = io::parse_obj(io::write_obj(b), "b.obj");
  ASSERT_TRUE(reread.ok());
  EXPECT_EQ(reread.value().mesh.vertex_count(), b.vertex_count());
  EXPECT_EQ(reread.value().mesh.face_count(), b.face_count());
  EXPECT_EQ(reread.value().mesh.material_libraries, b.material_libraries);
  EXPECT_EQ(reread.value().mesh.face_tags[0].group, "g\\");
  std::string dropped;
  io::write_ply(n, &dropped);
  EXPECT_NE(dropped.find("object/group/material"), std::string::npos) << dropped;
}

TEST(Metadata, ForgedSectionsNeverCrash) {
  std::mt19937 rng(12);
  Mesh m = qt::torus_grid(6, 5);
  add_tags(rng, m, 5);
  auto e = encode(m);
  ASSERT_TRUE(e.ok());
  auto c = read_container(e.value());
  ASSERT_TRUE(c.ok());
  const std::vector<uint8_t> conn(c.value().sections[0].bytes.begin(), c.value().sections[0].bytes.end());
  const std::vector<uint8_t> geo(c.value().sections[1].bytes.begin(), c.value().sections[1].bytes.end());
  const auto section = c.value().find(SectionId::kMetadata);
  const std::vector<uint8_t> meta(section.begin(), section.end());
  ASSERT_FALSE(meta.empty());
  const int rejected = qt::forged_sweep(rng, e.value(), SectionId::kMetadata, 2000, [](const Mesh& dm, const auto&) {
    if (!dm.face_tag_indices.empty()) ASSERT_EQ(dm.face_tag_indices.size(), dm.face_count());
    for (uint32_t x : dm.face_tag_indices) ASSERT_LT(x, dm.face_tags.size());
  });
  EXPECT_GT(rejected, 400);
  // Two metadata sections are corrupt.
  const Section twice[] = {{uint8_t(SectionId::kConnectivity), conn}, {uint8_t(SectionId::kGeometry), geo},
                           {uint8_t(SectionId::kMetadata), meta}, {uint8_t(SectionId::kMetadata), meta}};
  EXPECT_FALSE(decode(write_container(twice, 3, 3)).ok());
}
