// Round trips with topological comparison: fixed shapes, random campaigns by category, and
// every pure-quad manifold mesh of ../shared/corpus. Handle records must be 2g per component.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "obj.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// Encodes, decodes, compares exactly; returns the stream's handle count.
uint64_t expect_roundtrip(const Mesh& m, const std::string& what) {
  EncodeReport rep;
  auto enc = encode(m, {}, &rep);
  EXPECT_TRUE(enc.ok()) << what << ": " << (enc.ok() ? "" : enc.status().message);
  if (!enc.ok()) return 0;
  auto dec = decode(enc.value());
  EXPECT_TRUE(dec.ok()) << what << ": " << (dec.ok() ? "" : dec.status().message);
  if (!dec.ok()) return 0;
  auto diff = io::compare_roundtrip(m, dec.value(), rep);
  EXPECT_FALSE(diff.has_value()) << what << ": " << diff.value_or("");
  auto info = inspect(enc.value());
  EXPECT_TRUE(info.ok());
  return info.ok() ? info.value().handles : 0;
}

// 2 * genus of the capped surface, summed over components.
long long twice_genus(const Mesh& m) {
  const TopologyReport r = analyze(m);
  double g = 0;
  for (double x : r.component_genus) g += x;
  return static_cast<long long>(2 * g);
}

struct Tally {
  int meshes = 0;
  long long vertices = 0, faces = 0, handles = 0, max_genus = 0;
  void add(const Mesh& m, uint64_t h) {
    ++meshes, vertices += m.vertex_count(), faces += m.face_count(), handles += h;
    for (double g : analyze(m).component_genus) max_genus = std::max(max_genus, (long long)g);
  }
  void print(const char* name) const {
    std::printf("[campaign] %-28s meshes %5d  V %8lld  F %8lld  handles %6lld  max genus %lld\n",
                name, meshes, vertices, faces, handles, max_genus);
  }
};

void campaign_check(Tally& t, const Mesh& m, const std::string& what) {
  if (m.face_count() == 0) return;
  const uint64_t h = expect_roundtrip(m, what);
  EXPECT_EQ((long long)h, twice_genus(m)) << what << ": handle records != 2g";
  t.add(m, h);
}

}  // namespace

TEST(RoundTrip, FixedShapes) {
  Tally t;
  for (uint32_t n = 1; n <= 6; ++n) campaign_check(t, qt::cube_grid(n), "cube " + std::to_string(n));
  for (uint32_t m = 3; m <= 7; ++m)
    for (uint32_t n = 3; n <= 7; ++n)
      campaign_check(t, qt::torus_grid(m, n), "torus " + std::to_string(m) + "x" + std::to_string(n));
  for (uint32_t k = 3; k <= 11; ++k)
    campaign_check(t, qt::tube(k, 1 + k % 3), "odd/even tube " + std::to_string(k));
  for (uint32_t n = 1; n <= 6; ++n) campaign_check(t, qt::plane_grid(n, n + 1), "plane " + std::to_string(n));
  campaign_check(t, qt::make_mesh(4, {{0, 1, 2, 3}, {3, 2, 1, 0}}), "pillow");
  campaign_check(t, qt::merge({qt::cube_grid(2), qt::torus_grid(3, 5), qt::tube(3, 2)}), "mix");
  t.print("fixed shapes");
  EXPECT_GT(t.meshes, 40);
}

TEST(RoundTrip, IsolatedVerticesAndEmptyMeshes) {
  Mesh m = qt::cube_grid(1);
  for (int i = 0; i < 5; ++i) m.positions.insert(m.positions.end(), {1.5f, -2.0f, float(i)});
  expect_roundtrip(m, "cube + 5 isolated");
  Mesh cloud;
  cloud.positions = {1, 2, 3, 4, 5, 6};
  EncodeReport rep;
  auto enc = encode(cloud, {}, &rep);
  ASSERT_TRUE(enc.ok());
  auto dec = decode(enc.value());
  ASSERT_TRUE(dec.ok()) << dec.status().message;
  EXPECT_EQ(dec.value().positions, cloud.positions);
  EXPECT_EQ(dec.value().face_count(), 0u);
  auto empty = encode(Mesh{});
  ASSERT_TRUE(empty.ok());
  auto dec0 = decode(empty.value());
  ASSERT_TRUE(dec0.ok());
  EXPECT_EQ(dec0.value().vertex_count(), 0u);
}

TEST(RoundTrip, RandomVoxelGrowth) {
  std::mt19937 rng(1);
  Tally t;
  for (int i = 0; i < 150; ++i) {
    Mesh m = qt::random_growth(rng, 7, 10 + i % 60);
    campaign_check(t, qt::relabel(rng, m), "growth " + std::to_string(i));
  }
  t.print("voxel growth");
}

TEST(RoundTrip, RandomBernoulliVoxelsOfHighGenus) {
  std::mt19937 rng(2);
  Tally t;
  for (int i = 0; i < 150; ++i) {
    Mesh m = qt::random_voxels(rng, 3 + i % 5, 0.2 + 0.1 * (i % 7));
    campaign_check(t, qt::relabel(rng, m), "voxels " + std::to_string(i));
  }
  t.print("Bernoulli voxels");
  EXPECT_GE(t.max_genus, 3);
}

TEST(RoundTrip, RandomFaceDeletionsWithManyHoles) {
  std::mt19937 rng(3);
  Tally t;
  for (int i = 0; i < 200; ++i) {
    Mesh base = i % 3 == 0 ? qt::torus_grid(4 + i % 9, 5 + i % 7)
                : i % 3 == 1 ? qt::random_voxels(rng, 4, 0.5)
                             : qt::cube_grid(2 + i % 5);
    Mesh m = qt::delete_faces(rng, base, 0.01 + 0.34 * ((i * 37) % 100) / 100.0);
    campaign_check(t, qt::relabel(rng, m), "deletion " + std::to_string(i));
  }
  t.print("face deletions");
}

TEST(RoundTrip, RandomMultiComponentAndOddLoops) {
  std::mt19937 rng(4);
  Tally t;
  for (int i = 0; i < 150; ++i) {
    std::vector<Mesh> parts;
    const int n = 2 + i % 4;
    for (int p = 0; p < n; ++p) {
      switch ((i + p) % 4) {
        case 0: parts.push_back(qt::tube(3 + (i + p) % 9, 1 + p % 3)); break;
        case 1: parts.push_back(qt::torus_grid(3 + p, 3 + i % 5)); break;
        case 2: parts.push_back(qt::random_growth(rng, 5, 8 + p)); break;
        default: parts.push_back(qt::delete_faces(rng, qt::tube(5 + p, 4), 0.2)); break;
      }
    }
    campaign_check(t, qt::relabel(rng, qt::merge(parts)), "multi " + std::to_string(i));
  }
  t.print("components + odd loops");
}

TEST(RoundTrip, EveryPureQuadManifoldCorpusMesh) {
  std::ifstream manifest(QZ_CORPUS_DIR "/MANIFEST.tsv");
  ASSERT_TRUE(manifest) << "corpus not found at " QZ_CORPUS_DIR;
  std::string line;
  std::getline(manifest, line);
  int tried = 0, ok = 0;
  while (std::getline(manifest, line)) {
    std::vector<std::string> col;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) col.push_back(c);
    const bool pure_quad = col[5] == col[6];
    const bool manifold = col[13] == "0" && col[14].find("non_manifold_vertices") == std::string::npos &&
                          col[14].find("degenerate") == std::string::npos;
    const std::string path = QZ_CORPUS_DIR "/" + col[0];
    auto obj = io::read_obj(path);
    ASSERT_TRUE(obj.ok()) << obj.status().message;
    const Mesh& m = obj.value().mesh;
    auto enc = encode(m);
    if (!(pure_quad && manifold)) {
      // Must be refused cleanly (later issues make these lossless) or round-trip.
      if (!enc.ok()) EXPECT_FALSE(enc.status().message.empty());
      else expect_roundtrip(m, col[0]);
      continue;
    }
    ++tried;
    const uint64_t h = expect_roundtrip(m, col[0]);
    EXPECT_EQ((long long)h, twice_genus(m)) << col[0];
    ok += !::testing::Test::HasFailure();
  }
  std::printf("[corpus] pure-quad manifold meshes round-tripped: %d of %d\n", ok, tried);
  EXPECT_EQ(tried, 22);
}
