// PLY input and output: ascii and both binary byte orders, any face degree, errors that name
// the problem, and other properties dropped with a warning, never silently.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>

#include "quadzip/io.h"
#include "random_meshes.h"

using namespace quadzip;

TEST(Ply, AsciiWithExtraPropertiesAndMixedFaces) {
  const char* text =
      "ply\nformat ascii 1.0\ncomment test\nelement vertex 5\n"
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n0.1 -2.5e-3 7 9\n"
      "4 0 1 2 3\n3 0 3 4\n";
  auto r = io::parse_ply(text, "m.ply");
  ASSERT_TRUE(r.ok()) << r.status().message;
  const Mesh& m = r.value().mesh;
  ASSERT_EQ(m.vertex_count(), 5u);
  ASSERT_EQ(m.face_count(), 2u);
  EXPECT_EQ(m.face_degree(1), 3u);
  EXPECT_EQ(m.positions[12], strtof("0.1", nullptr));
  EXPECT_EQ(m.positions[13], strtof("-2.5e-3", nullptr));
  ASSERT_EQ(r.value().warnings.size(), 1u);
  EXPECT_NE(r.value().warnings[0].find("vertex.red"), std::string::npos);
}

TEST(Ply, BinaryWriterRoundTripsExactly) {
  std::mt19937 rng(21);
  Mesh m = gen::split_quads(rng, gen::torus_grid(6, 7), 0.3);
  for (float& x : m.positions) x = std::bit_cast<float>(uint32_t(rng()) & 0xbf7fffffu);
  const std::string ply = io::write_ply(m);
  ASSERT_TRUE(io::looks_like_ply(ply));
  auto r = io::parse_ply(ply, "w.ply");
  ASSERT_TRUE(r.ok()) << r.status().message;
  EXPECT_EQ(std::memcmp(r.value().mesh.positions.data(), m.positions.data(), 4 * m.positions.size()), 0);
  EXPECT_EQ(r.value().mesh.face_indices, m.face_indices);
  EXPECT_EQ(r.value().mesh.face_offsets, m.face_offsets);
  EXPECT_TRUE(r.value().warnings.empty());
}

TEST(Ply, BigEndianDoublesAndShortIndices) {
  std::string s = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n"
                  "property double y\nproperty double z\nelement face 1\n"
                  "property list uchar ushort vertex_indices\nend_header\n";
  auto be64 = [&](double d) {
    const uint64_t u = std::bit_cast<uint64_t>(d);
    for (int i = 7; i >= 0; --i) s += char(u >> (8 * i));
  };
  for (double d : {0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, -2.25, 3.0}) be64(d);
  s += char(3);
  for (int v : {0, 1, 2}) s += char(0), s += char(v);
  auto r = io::parse_ply(s, "be.ply");
  ASSERT_TRUE(r.ok()) << r.status().message;
  EXPECT_EQ(r.value().mesh.positions, (std::vector<float>{0, 0, 0, 1.5f, 0, 0, 0, -2.25f, 3}));
  EXPECT_EQ(r.value().mesh.face_indices, (std::vector<uint32_t>{0, 1, 2}));
}

// Rhino writes its headers with CR alone (and others with CR LF): the first line's ending is
// every header line's, so a binary body whose first byte is an LF (here x = 1.0e-36-ish, its
// low byte 0x0A) is not taken for part of the header's end.
TEST(Ply, HeaderLinesEndingInCrAloneOrCrLf) {
  for (const std::string eol : {"\r", "\r\n", "\n"}) {
    std::string s = "ply" + eol + "format binary_little_endian 1.0" + eol + "comment Rhino" + eol +
                    "element vertex 3" + eol + "property float x" + eol + "property float y" + eol + "property float z" +
                    eol + "element face 1" + eol + "property list uchar int vertex_indices" + eol + "end_header" + eol;
    const float xs[9] = {std::bit_cast<float>(0x0400000Au), 0, 0, 1, 0, 0, 0, 1, 0};
    for (float x : xs) s.append(reinterpret_cast<const char*>(&x), 4);
    s += char(3);
    for (int32_t v : {0, 1, 2}) s.append(reinterpret_cast<const char*>(&v), 4);
    auto r = io::parse_ply(s, "rhino.ply");
    ASSERT_TRUE(r.ok()) << r.status().message;
    EXPECT_EQ(std::memcmp(r.value().mesh.positions.data(), xs, sizeof xs), 0);
    EXPECT_EQ(r.value().mesh.face_indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_TRUE(io::parse_mesh(s, "rhino.ply").ok());  // found as PLY by its first line
  }
}

TEST(Ply, HeaderEndingTheFileIsAnEmptyBodyNotACrash) {
  // Found by fuzz_obj: `end_header` as the last line, without a newline.
  auto r = io::parse_ply("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                         "property float z\nend_header", "eof.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message.find("eof.ply"), std::string::npos) << r.status().message;
  auto empty = io::parse_ply("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                             "property float z\nend_header", "empty.ply");
  EXPECT_TRUE(empty.ok());
}

TEST(Ply, ErrorsNameTheProblem) {
  auto no_end = io::parse_ply("ply\nformat ascii 1.0\nelement vertex 1\n", "a.ply");
  ASSERT_FALSE(no_end.ok());
  EXPECT_NE(no_end.status().message.find("end_header"), std::string::npos);
  auto bad_format = io::parse_ply("ply\nformat binary_middle 1.0\nend_header\n", "b.ply");
  ASSERT_FALSE(bad_format.ok());
  EXPECT_NE(bad_format.status().message.find("b.ply:2"), std::string::npos);
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto range = io::parse_ply(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "c.ply");
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.status().message.find("references vertex 8"), std::string::npos);
  auto truncated = io::parse_ply(head + "0 0 0\n1 0 0\n", "d.ply");
  ASSERT_FALSE(truncated.ok());
  std::string bin = io::write_ply(gen::cube_grid(2));
  bin.resize(bin.size() - 3);
  EXPECT_FALSE(io::parse_ply(bin, "e.ply").ok());
}

TEST(Ply, ElementWithoutPropertiesAndAHugeCountIsNotLoopedOver) {
  // Found by fuzz_obj: an element of 23 billion rows and no properties consumed no bytes per
  // row and spun for minutes. Such rows hold nothing; they are skipped at once.
  std::string text = "ply\nformat binary_little_endian 1.0\nelement blob 23333333333\n"
                     "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  text.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  const unsigned char face[13] = {3, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0};
  text.append(reinterpret_cast<const char*>(face), sizeof face);
  auto r = io::parse_ply(text, "blob.ply");
  ASSERT_TRUE(r.ok()) << r.status().message;
  EXPECT_EQ(r.value().mesh.vertex_count(), 3u);
  EXPECT_EQ(r.value().mesh.face_count(), 1u);
  ASSERT_FALSE(r.value().warnings.empty());  // the element is named as dropped
  EXPECT_NE(r.value().warnings[0].find("blob"), std::string::npos);
}

// The writer's ranges on threads write the same bytes as one thread: vertices with colours and
// per-corner texture coordinates (a face list of them), faces of mixed degrees.
TEST(Ply, ThreadsWriteTheSameBytes) {
  std::mt19937 rng(5);
  Mesh m = gen::split_quads(rng, gen::torus_grid(400, 300), 0.3);
  m.colors.resize(m.positions.size());
  for (size_t i = 0; i < m.colors.size(); ++i) m.colors[i] = float(i % 251);
  for (size_t c = 0; c < m.face_indices.size(); ++c) {
    m.texcoord_indices.push_back(uint32_t(c % 1000));
    if (c < 1000) m.texcoords.insert(m.texcoords.end(), {float(c) / 1000, 0.5f});
  }
  ASSERT_GT(m.vertex_count() + m.face_count(), 1u << 18);
  std::string dropped;
  const std::string one = io::write_ply(m, &dropped, 1);
  EXPECT_TRUE(dropped.empty()) << dropped;
  EXPECT_EQ(io::write_ply(m, nullptr, 2), one);
  EXPECT_EQ(io::write_ply(m, nullptr, 7), one);
  auto back = io::parse_ply(one, "t.ply");
  ASSERT_TRUE(back.ok()) << back.status().message;
  EXPECT_EQ(back.value().mesh.face_indices, m.face_indices);
  EXPECT_EQ(back.value().mesh.colors, m.colors);
}

// The block reader of the common binary layout (float x y z; one `list uchar int` face
// property) reads what the value-by-value reader reads from the same rows with one more vertex
// property (which sends them down the general path), bit for bit; and its errors name the face.
TEST(Ply, BlockReadBinaryMatchesTheGeneralReader) {
  Mesh m = gen::torus_grid(9, 7);
  m.positions[4] = -0.0f, m.positions[5] = 1e-30f;
  m.face_indices.clear(), m.face_offsets.clear();
  const Mesh grid = gen::torus_grid(9, 7);
  for (size_t f = 0; f < grid.face_count(); ++f) {  // quads, then a triangle and a pentagon
    auto c = grid.face(f);
    if (f == 3) m.add_face(std::vector<uint32_t>{c[0], c[1], c[2]});
    else if (f == 4) m.add_face(std::vector<uint32_t>{c[0], c[1], c[2], c[3], 60});
    else m.add_face(std::vector<uint32_t>(c.begin(), c.end()));
  }
  const std::string fast = io::write_ply(m);
  auto a = io::parse_ply(fast, "fast.ply");
  ASSERT_TRUE(a.ok()) << a.status().message;
  // The same rows with a uchar after z: every vertex row read value by value.
  std::string slow = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(m.vertex_count()) +
                     "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar flag\nelement face " +
                     std::to_string(m.face_count()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    slow.append(reinterpret_cast<const char*>(&m.positions[3 * v]), 12);
    slow.push_back(char(v));
  }
  const size_t header = fast.find("end_header\n") + 11;
  slow.append(fast.substr(header + 12 * m.vertex_count()));
  auto b = io::parse_ply(slow, "slow.ply");
  ASSERT_TRUE(b.ok()) << b.status().message;
  ASSERT_EQ(a.value().mesh.positions.size(), b.value().mesh.positions.size());
  EXPECT_EQ(0, std::memcmp(a.value().mesh.positions.data(), b.value().mesh.positions.data(), 4 * m.positions.size()));
  EXPECT_EQ(a.value().mesh.face_indices, b.value().mesh.face_indices);
  EXPECT_EQ(a.value().mesh.face_offsets, b.value().mesh.face_offsets);
  EXPECT_EQ(a.value().mesh.face_indices, m.face_indices);
  // A face naming a vertex past the end, a degenerate face, a cut file: named errors.
  std::string range = fast;
  const size_t first_face = header + 12 * m.vertex_count();
  range[first_face + 1] = char(200);
  auto r = io::parse_ply(range, "range.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message.find("face 1 references vertex 201"), std::string::npos) << r.status().message;
  std::string two = fast;
  two[first_face] = 2;
  auto t = io::parse_ply(two, "two.ply");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message.find("face 1 has fewer than 3 corners"), std::string::npos) << t.status().message;
  auto cut = io::parse_ply(fast.substr(0, fast.size() - 5), "cut.ply");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message.find("cut.ply"), std::string::npos);
  // No rows at all (found by the fuzz_obj replay under UBSan: a copy of zero bytes from null).
  auto empty = io::parse_ply(io::ply_header(0, 0), "empty.ply");
  ASSERT_TRUE(empty.ok()) << empty.status().message;
  EXPECT_EQ(empty.value().mesh.vertex_count(), 0u);
  EXPECT_EQ(empty.value().mesh.face_count(), 0u);
}
