// The topology report against ../shared/corpus/MANIFEST.tsv, which mesh_stats.py (an
// independent implementation) produced.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "quadzip/analysis.h"
#include "core/twins.h"
#include "quadzip/io.h"
#include "random_meshes.h"

using namespace quadzip;

TEST(Topology, MatchesTheCorpusManifest) {
  std::ifstream manifest(QZ_CORPUS_DIR "/MANIFEST.tsv");
  ASSERT_TRUE(manifest);
  std::string line;
  std::getline(manifest, line);
  int rows = 0;
  while (std::getline(manifest, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, '\t');) c.push_back(x);
    auto obj = io::read_obj(QZ_CORPUS_DIR "/" + c[0]);
    ASSERT_TRUE(obj.ok()) << obj.status().message;
    const TopologyReport r = analyze(obj.value().mesh);
    size_t quads = 0, tris = 0, other = 0;
    for (auto [d, n] : r.degree_histogram) (d == 4 ? quads : d == 3 ? tris : other) += n;
    SCOPED_TRACE(c[0]);
    EXPECT_EQ(std::to_string(r.vertices), c[4]);
    EXPECT_EQ(std::to_string(r.faces), c[5]);
    EXPECT_EQ(std::to_string(quads), c[6]);
    EXPECT_EQ(std::to_string(tris), c[7]);
    EXPECT_EQ(std::to_string(other), c[8]);
    EXPECT_EQ(std::to_string(r.boundary_loops), c[9]);
    EXPECT_EQ(std::to_string(r.components), c[10]);
    EXPECT_EQ(std::to_string(r.euler_characteristic), c[11]);
    EXPECT_EQ(std::to_string(r.non_manifold_edges), c[13]);
    ++rows;
  }
  EXPECT_EQ(rows, 48);
}

TEST(Topology, GenusPerComponentOfKnownShapes) {
  const TopologyReport r = analyze(gen::merge(
      {gen::torus_grid(3, 4), gen::cube_grid(2), gen::tube(5, 3)}));
  ASSERT_EQ(r.components, 3u);
  EXPECT_EQ(r.component_genus, (std::vector<double>{1, 0, 0}));
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_TRUE(r.codec_ready);
}

// Twins by buckets per start vertex give exactly what sorting every (from, to) key gives: the
// lowest-numbered edge running back, and the same first repeated pair, on closed and open edge
// sets, with repeats, with high-valence hubs, and with sparse (forged) vertex ids.
TEST(Topology, TwinsByBucketsMatchTwinsBySorting) {
  std::mt19937 rng(81);
  for (int trial = 0; trial < 300; ++trial) {
    const uint32_t nv = 2 + rng() % (trial % 4 == 0 ? 2000 : 40);
    const uint32_t ne = rng() % 3000;
    std::vector<uint32_t> from(ne), to(ne);
    for (uint32_t e = 0; e < ne; ++e) {
      from[e] = trial % 5 == 0 && e % 3 == 0 ? 0 : rng() % nv;  // a hub at vertex 0
      to[e] = rng() % nv;
      if (trial % 7 == 0 && e % 11 == 0) from[e] = 0xfffffff0u + rng() % 15;  // sparse ids
      if (e > 0 && rng() % 4 == 0) from[e] = to[e - 1], to[e] = from[e - 1];  // a twin
    }
    auto f = [&](uint32_t e) { return from[e]; };
    auto t = [&](uint32_t e) { return to[e]; };
    const core::Twins a = core::match_twins(ne, f, t), b = core::match_twins_by_sorting(ne, f, t);
    ASSERT_EQ(a.twin, b.twin) << trial;
    EXPECT_EQ(a.repeated_a, b.repeated_a) << trial;
    EXPECT_EQ(a.repeated_b, b.repeated_b) << trial;
  }
}
