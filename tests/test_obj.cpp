// OBJ reader and writer: corner forms, relative indices, errors with line numbers, warnings
// for what is dropped, exact float32 round trip of the writer.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "quadzip/io.h"

using namespace quadzip;

TEST(ObjReader, AllCornerFormsAndNegativeIndices) {
  const char* text =
      "# a quad four ways\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvn 0 0 1\n"
      "f 1 2 3 4\n"
      "f 1/1 2/1 3/1 4/1\n"
      "f 1//1 2//1 3//1 4//1\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
      "f -4 -3 -2 -1\n"
      "f 1 2 \\\n 3 4\n";
  auto r = io::parse_obj(text, "q.obj");
  ASSERT_TRUE(r.ok()) << r.status().message;
  const Mesh& m = r.value().mesh;
  ASSERT_EQ(m.face_count(), 6u);
  for (size_t f = 0; f < 6; ++f)
    EXPECT_EQ(std::vector<uint32_t>(m.face(f).begin(), m.face(f).end()),
              (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(r.value().face_lines[5], 13u);  // the line the continued face starts on
  EXPECT_EQ(r.value().texcoords, 1u);
  EXPECT_EQ(r.value().normals, 1u);
  EXPECT_TRUE(r.value().warnings.empty());  // vt and vn are kept now
  ASSERT_EQ(m.texcoord_indices.size(), 24u);
  EXPECT_EQ(m.texcoord_indices[0], kNoAttribute);  // f 1 2 3 4
  EXPECT_EQ(m.texcoord_indices[4], 0u);            // f 1/1 ...
  EXPECT_EQ(m.texcoord_indices[8], kNoAttribute);  // f 1//1 ...
  EXPECT_EQ(m.normal_indices[8], 0u);
  EXPECT_EQ(m.normal_indices[12], 0u);             // f 1/1/1 ...
}

TEST(ObjReader, ErrorsNameFileAndLine) {
  auto bad_coord = io::parse_obj("v 0 0 0\nv 1 x 0\n", "m.obj");
  ASSERT_FALSE(bad_coord.ok());
  EXPECT_EQ(bad_coord.status().message.rfind("m.obj:2: ", 0), 0u) << bad_coord.status().message;
  auto bad_index = io::parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n", "m.obj");
  ASSERT_FALSE(bad_index.ok());
  EXPECT_NE(bad_index.status().message.find("m.obj:4: "), std::string::npos);
  EXPECT_NE(bad_index.status().message.find("vertex 9"), std::string::npos);
  auto zero = io::parse_obj("v 0 0 0\nf 0 1 1\n", "m.obj");
  EXPECT_FALSE(zero.ok());
  auto before_first = io::parse_obj("v 0 0 0\nf -2 1 1\n", "m.obj");
  EXPECT_FALSE(before_first.ok());
  auto two = io::parse_obj("v 0 0 0\nv 1 1 1\nf 1 2\n", "m.obj");
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.status().message.find("fewer than 3"), std::string::npos);
}

TEST(ObjReader, IgnoredStatementsAreReportedNotSilent) {
  auto r = io::parse_obj("l 1 2\nvp 0.5 0.5\nv 0 0 0\nv 1 0 0\ncstype bezier\nl 2 1\n", "m.obj");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value().warnings.size(), 3u);
  EXPECT_EQ(r.value().warnings[1], "2 `l` lines ignored");  // sorted by keyword
  // Tag lines that no face follows have nothing to belong to: said, not silent.
  auto tail = io::parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl unused\n", "m.obj");
  ASSERT_TRUE(tail.ok());
  ASSERT_EQ(tail.value().warnings.size(), 1u);
  EXPECT_NE(tail.value().warnings[0].find("no face follows"), std::string::npos) << tail.value().warnings[0];
}

TEST(MeshFiles, WhatIsNotAMeshIsRefusedByName) {
  const auto message = [](std::string_view bytes) {
    auto r = io::parse_mesh(bytes, "x");
    return r.ok() ? std::string("accepted") : r.status().message;
  };
  using namespace std::string_literals;
  EXPECT_EQ(message("\x7f" "ELF\x02\x01\x01"s), "x: not a mesh file: this is an ELF executable");
  EXPECT_EQ(message("\x89PNG\r\n\x1a\n"s), "x: not a mesh file: this is a PNG image");
  EXPECT_NE(message("QZIP\x08\x00"s).find("a quadzip stream already"), std::string::npos);
  EXPECT_EQ(message("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\x01" "bad\n"s),
            "x:5: not an OBJ or PLY text file: byte 32 is binary (0x01)");
  EXPECT_EQ(message("hello world\nmore words\n"), "x:1: no `v` or `f` line in the file: not an OBJ mesh (this line starts with `hello`)");
  // UTF-8 in names and comments is text; a file of comments only is an empty mesh
  EXPECT_EQ(message("# \xc3\xa9t\xc3\xa9\no caf\xc3\xa9\nv 0 0 0\n"), "accepted");
  EXPECT_EQ(message("# nothing here\n"), "accepted");
  // what an ignored line is called is printable, however the line starts
  auto r = io::parse_obj("v 0 0 0\n\x1b[31mred\n", "m.obj");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().warnings.back(), "1 `\\x1b[31mred` line ignored");
}

TEST(ObjReader, ParsesLikeStrtofRoundingOnce) {
  // 1.00000005960464477539 is exactly halfway between two floats rounded up from below by
  // the trailing digits: strtof and from_chars give 1.0000001, (float)strtod may differ.
  auto r = io::parse_obj("v 0.1 -2.5e-3 +7\nv 1.000000059604644775390625001 3.4028235e38 -0\n", "m");
  ASSERT_TRUE(r.ok()) << r.status().message;
  const auto& p = r.value().mesh.positions;
  EXPECT_EQ(p[0], strtof("0.1", nullptr));
  EXPECT_EQ(p[1], strtof("-2.5e-3", nullptr));
  EXPECT_EQ(p[2], 7.0f);
  EXPECT_EQ(p[3], strtof("1.000000059604644775390625001", nullptr));
  EXPECT_EQ(p[4], strtof("3.4028235e38", nullptr));
  EXPECT_TRUE(std::signbit(p[5]));
}

TEST(ObjWriter, EveryFloatRoundTripsBitForBit) {
  std::mt19937 rng(7);
  Mesh m;
  for (int i = 0; i < 30000; ++i) {
    uint32_t bits = rng();
    float f;
    std::memcpy(&f, &bits, 4);
    if (!std::isfinite(f)) f = float(i);
    m.positions.push_back(f);
  }
  m.add_face(std::vector<uint32_t>{0, 1, 2, 3});
  auto back = io::parse_obj(io::write_obj(m), "w");
  ASSERT_TRUE(back.ok()) << back.status().message;
  ASSERT_EQ(back.value().mesh.positions.size(), m.positions.size());
  EXPECT_EQ(std::memcmp(back.value().mesh.positions.data(), m.positions.data(),
                        4 * m.positions.size()), 0);
  EXPECT_EQ(back.value().mesh.face_indices, m.face_indices);
}

// Mapped or read, a file's bytes are the same; what cannot be mapped is read; a missing file
// is named; a moved-from FileBytes gives its bytes up whole.
TEST(MeshFiles, FileBytesAreTheFileMappedOrRead) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/file_bytes.bin", empty = dir + "/file_bytes_empty.bin";
  std::string content(300000, '\0');
  std::mt19937 rng(7);
  for (char& c : content) c = char(rng());
  ASSERT_FALSE(io::write_file_atomic(path, content, true).has_value());
  ASSERT_FALSE(io::write_file_atomic(empty, "", true).has_value());

  auto mapped = io::FileBytes::read(path);
  ASSERT_TRUE(mapped.ok()) << mapped.status().message;
  EXPECT_EQ(mapped.value().text(), content);
  auto read = io::read_file(path);
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(std::equal(read.value().begin(), read.value().end(), mapped.value().bytes().begin(),
                         mapped.value().bytes().end()));

  io::FileBytes moved = std::move(mapped).value();
  EXPECT_EQ(moved.size(), content.size());
  io::FileBytes other(std::vector<uint8_t>{1, 2, 3});
  other = std::move(moved);  // (what `other` owned is released, the mapping taken over)
  EXPECT_EQ(other.text(), content);

  auto none = io::FileBytes::read(empty);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none.value().size(), 0u);
  auto missing = io::FileBytes::read(dir + "/no_such_file.obj");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message, dir + "/no_such_file.obj: cannot open for reading");
  std::remove(path.c_str());
  std::remove(empty.c_str());
}

// A mapped input cut short while an output is written from it ends the process (SIGBUS);
// remove_partial_files(), from the handler, leaves no temporary output behind, and nothing
// at the output's name. In a child process: the signal ends it.
TEST(MeshFiles, PartialOutputsGoWhenAMappedInputIsCutShort) {
  const std::string dir = ::testing::TempDir() + "/partial_outputs";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string input = dir + "/input.bin";
  ASSERT_FALSE(io::write_file_atomic(input, std::string(1 << 20, 'q'), true).has_value());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGBUS, [](int) {
      io::remove_partial_files();
      ::_exit(7);
    });
    auto in = io::FileBytes::read(input);
    io::PartialFile first, second, committed;
    if (!in.ok() || first.open(dir + "/a.ply", false) || second.open(dir + "/b.ply", false) ||
        committed.open(dir + "/c.ply", false) || !first.write_at(0, "ply\n") || !committed.write_at(0, "done") ||
        committed.commit())
      ::_exit(2);
    if (::truncate(input.c_str(), 0) != 0) ::_exit(3);
    volatile uint8_t sum = 0;
    for (uint8_t b : in.value().bytes()) sum = uint8_t(sum + b);  // past the file's end: SIGBUS
    ::_exit(4);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 7);
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"c.ply", "input.bin"}));
  std::filesystem::remove_all(dir);
}
