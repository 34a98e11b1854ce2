// quadify (thesis 4.1.1) on the corpus: V + E + F vertices and sum(deg) quads, oriented like the
// faces; a manifold, oriented polygon mesh becomes a quad mesh the codec takes and round-trips.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "quadzip/analysis.h"
#include "quadzip/io.h"
#include "random_meshes.h"

using namespace quadzip;

TEST(Quadify, OneQuadPerCornerAroundTheCentre) {
  Mesh tri = gen::make_mesh(3, {{0, 1, 2}});
  auto q = quadify(tri);
  ASSERT_TRUE(q.ok());
  ASSERT_EQ(q.value().vertex_count(), 3u + 3u + 1u);
  ASSERT_EQ(q.value().face_count(), 3u);
  // Corner 0: (v0, mid(v0 v1), centre, mid(v2 v0)) with midpoints numbered by first use.
  EXPECT_EQ(std::vector<uint32_t>(q.value().face(0).begin(), q.value().face(0).end()),
            (std::vector<uint32_t>{0, 3, 6, 5}));
  EXPECT_EQ(q.value().positions[3 * 6], (tri.positions[0] + tri.positions[3] + tri.positions[6]) / 3);
}

TEST(Quadify, CorpusCountsAndRoundTrips) {
  std::ifstream manifest(QZ_CORPUS_DIR "/MANIFEST.tsv");
  ASSERT_TRUE(manifest);
  std::string line;
  std::getline(manifest, line);
  int converted = 0, coded = 0;
  while (std::getline(manifest, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, '\t');) c.push_back(x);
    auto obj = io::read_obj(QZ_CORPUS_DIR "/" + c[0]);
    ASSERT_TRUE(obj.ok());
    const Mesh& m = obj.value().mesh;
    const TopologyReport r = analyze(m);
    if (r.degenerate_faces || r.bad_indices) continue;
    auto q = quadify(m);
    ASSERT_TRUE(q.ok()) << c[0];
    SCOPED_TRACE(c[0]);
    EXPECT_EQ(q.value().vertex_count(), m.vertex_count() + r.edges + m.face_count());
    EXPECT_EQ(q.value().face_count(), m.face_indices.size());
    ++converted;
    const bool manifold = r.non_manifold_edges == 0 && r.non_manifold_vertices == 0 &&
                          r.inconsistent_edges == 0;
    const TopologyReport rq = analyze(q.value());
    EXPECT_EQ(rq.codec_ready, manifold) << rq.codec_problem;
    if (!rq.codec_ready) continue;
    EncodeReport rep;
    auto enc = encode(q.value(), {}, &rep);
    ASSERT_TRUE(enc.ok());
    auto dec = decode(enc.value());
    ASSERT_TRUE(dec.ok());
    EXPECT_FALSE(io::compare_roundtrip(q.value(), dec.value(), rep).has_value());
    ++coded;
  }
  std::printf("[quadify] %d corpus meshes converted, %d of them coded and round-tripped\n", converted, coded);
  EXPECT_GE(coded, 30);
}
