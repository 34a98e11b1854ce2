// Golden .qz files of every format this build reads (v1 thesis, v4 delaunay2d, v13) decode to the same mesh:
// tests/golden/v<major>/NAME.qz decodes to exactly the text of NAME.obj (our writer's output).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "quadzip/io.h"

using namespace quadzip;
namespace fs = std::filesystem;

TEST(GoldenFiles, EveryVersionKeepsDecoding) {
  int files = 0;
  for (const auto& dir : fs::directory_iterator(QZ_GOLDEN_DIR)) {
    if (!dir.is_directory()) continue;
    for (const auto& e : fs::directory_iterator(dir.path())) {
      if (e.path().extension() != ".qz") continue;
      SCOPED_TRACE(e.path().string());
      auto bytes = io::read_file(e.path().string());
      ASSERT_TRUE(bytes.ok());
      auto mesh = decode(bytes.value());
      ASSERT_TRUE(mesh.ok()) << mesh.status().message;
      std::ifstream want(fs::path(e.path()).replace_extension(".obj"));
      ASSERT_TRUE(want) << "missing expected .obj";
      std::stringstream ss;
      ss << want.rdbuf();
      EXPECT_EQ(io::write_obj(mesh.value()), ss.str());
      auto info = inspect(bytes.value());
      ASSERT_TRUE(info.ok());
      EXPECT_EQ("v" + std::to_string(info.value().format_major), dir.path().filename().string());
      // decode() with the facts: the same mesh and the same facts, from one decoding
      StreamInfo both;
      auto again = decode(bytes.value(), &both);
      ASSERT_TRUE(again.ok());
      EXPECT_EQ(io::write_obj(again.value()), ss.str());
      EXPECT_EQ(io::stream_info_json(both), io::stream_info_json(info.value()));
      EXPECT_EQ(both.bytes_opcodes, info.value().bytes_opcodes);
      EXPECT_EQ(both.repaired, info.value().repaired);
      ++files;
    }
  }
  EXPECT_GE(files, 5);
}

TEST(GoldenFiles, DecodeWithFactsLeavesThemOnError) {
  StreamInfo info;
  info.vertices = 7;
  const std::vector<uint8_t> junk = {'Q', 'Z', 'I', 'P', 8, 0, 1, 2};
  EXPECT_FALSE(decode(junk, &info).ok());
  EXPECT_EQ(info.vertices, 7u);
}
