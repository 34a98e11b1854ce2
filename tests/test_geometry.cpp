// Geometry coding: exact float32 round trips of awkward values, the decimal-grid mode with
// escapes, the quantization bound, and that predictions never read a vertex not yet decoded.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <random>

#include "quadzip/analysis.h"
#include "connectivity/edge_table.h"
#include "connectivity/forward_codec.h"
#include "core/poles.h"
#include "entropy/bypass_bits.h"
#include "geometry/geometry_codec.h"
#include "geometry/geometry_codec_testing.h"
#include "geometry/manifold_check.h"
#include "geometry/mirror.h"
#include "geometry/position_store.h"
#include "geometry/predict.h"
#include "geometry/topology.h"
#include "quadzip/io.h"
#include "stream/container.h"
#include "forge.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

Mesh with_positions(Mesh m, const std::vector<float>& values) {
  for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = values[i % values.size()];
  return m;
}

EncodeReport roundtrip_exact(const Mesh& m) {
  EncodeReport rep;
  auto enc = encode(m, {}, &rep);
  EXPECT_TRUE(enc.ok());
  auto dec = decode(enc.value());
  EXPECT_TRUE(dec.ok()) << (dec.ok() ? "" : dec.status().message);
  if (dec.ok()) EXPECT_FALSE(io::compare_roundtrip(m, dec.value(), rep).has_value());
  return rep;
}

}  // namespace

TEST(Geometry, AwkwardFloatsRoundTripBitForBit) {
  const std::vector<float> values = {
      0.0f, -0.0f, INFINITY, -INFINITY, std::bit_cast<float>(0x7fc00001u),
      std::bit_cast<float>(0xffa00000u), 1e-45f, -1e-40f, 3.4028235e38f, -3.4028235e38f, 1.0f,
      std::nextafter(1.0f, 2.0f), 123456.789f};
  const EncodeReport rep = roundtrip_exact(with_positions(qt::torus_grid(7, 9), values));
  EXPECT_EQ(rep.format, kFormatMajor);
}

TEST(Geometry, RandomBitPatternsRoundTripExactly) {
  std::mt19937 rng(11);
  Mesh m = qt::cube_grid(6);
  for (float& x : m.positions) x = std::bit_cast<float>(uint32_t(rng()));
  roundtrip_exact(m);
}

TEST(Geometry, DecimalGridIsChosenAndEscapesStayExact) {
  std::mt19937 rng(12);
  Mesh m = qt::torus_grid(20, 30);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const int n = int(rng() % 2000000) - 1000000;
    m.positions[i] = std::strtof((std::to_string(n / 1000) + "." +
                                  std::to_string(1000 + std::abs(n) % 1000).substr(1)).c_str(), nullptr);
    if (n < 0 && n / 1000 == 0) m.positions[i] = -m.positions[i];
  }
  m.positions[5] = 0.1234567f;  // off the 3-decimal grid: an escape
  m.positions[77] = NAN;
  const EncodeReport rep = roundtrip_exact(m);
  EXPECT_EQ(rep.geometry_mode, 3u);
  EXPECT_EQ(rep.decimals, 3u);
}

TEST(Geometry, QuantizationErrorIsWithinHalfAStep) {
  std::mt19937 rng(13);
  Mesh m = qt::cube_grid(8);
  for (float& x : m.positions) x = float(rng() % 100000) / 977.0f - 40.0f;
  for (uint32_t bits : {1u, 2u, 8u, 11u, 14u, 20u, 30u}) {
    EncodeOptions opt;
    opt.quantization_bits = bits;
    EncodeReport rep;
    auto enc = encode(m, opt, &rep);
    ASSERT_TRUE(enc.ok());
    auto dec = decode(enc.value());
    ASSERT_TRUE(dec.ok());
    double measured = 0;
    auto diff = io::compare_roundtrip(m, dec.value(), rep, rep.max_error * (1 + 1e-9) + 1e-5, &measured);
    EXPECT_FALSE(diff.has_value()) << bits << ": " << diff.value_or("");
    EXPECT_LE(measured, rep.max_error + 1e-5) << bits;
    EXPECT_GT(rep.max_error, 0) << bits;
  }
}

TEST(Geometry, OptionsOutOfRangeAreRefused) {
  EncodeOptions opt;
  opt.quantization_bits = 31;
  EXPECT_EQ(encode(qt::cube_grid(1), opt).status().code, Error::kInvalidArgument);
  opt.quantization_bits = 12;
  opt.format = kThesisFormat;  // raw positions only
  EXPECT_EQ(encode(qt::cube_grid(1), opt).status().code, Error::kInvalidArgument);
  opt.quantization_bits = 0;
  for (uint32_t development : {2u, 3u, 5u, 6u, 7u, 8u, 9u, 10u, 11u, 12u, 14u}) {  // no longer (or not yet) written
    opt.format = development;
    EXPECT_EQ(encode(qt::cube_grid(1), opt).status().code, Error::kInvalidArgument) << development;
  }
}

TEST(Geometry, PredictionsReadOnlyDecodedVertices) {
  // Replace every vertex after r by garbage: the prediction of r must not change.
  std::mt19937 rng(14);
  Mesh m = qt::relabel(rng, qt::delete_faces(rng, qt::torus_grid(9, 11), 0.1));
  EncodeReport rep;
  ASSERT_TRUE(encode(m, {}, &rep).ok());
  std::vector<uint32_t> rank(m.vertex_count());
  for (uint32_t i = 0; i < rank.size(); ++i) rank[rep.vertex_order[i]] = i;
  std::vector<uint32_t> corners;
  for (auto [f, rot] : rep.face_order)
    for (uint32_t i = 0; i < 4; ++i) corners.push_back(rank[m.face(f)[(rot + i) % 4]]);
  const geom::Topology topo(uint32_t(rank.size()), corners);
  std::vector<int64_t> v(3 * rank.size());
  for (auto& x : v) x = int64_t(rng() % 1000);
  for (uint32_t r = 0; r < rank.size(); r += 7) {
    int64_t a[3], b[3];
    geom::predict<geom::IntDomain>(topo, v.data(), r, a);
    std::vector<int64_t> w = v;
    for (size_t i = 3 * size_t{r}; i < w.size(); ++i) w[i] = int64_t(rng());
    geom::predict<geom::IntDomain>(topo, w.data(), r, b);
    EXPECT_EQ(std::vector<int64_t>(a, a + 3), std::vector<int64_t>(b, b + 3)) << r;
  }
}

namespace {

// The decoder's topology of an encoded mesh, and its positions (scaled to integers) in decoder
// order: what the predictor sees.
struct DecoderView {
  std::vector<uint32_t> corners, offsets{0};
  std::vector<int64_t> v;
};
DecoderView decoder_view(const Mesh& m) {
  EncodeReport rep;
  EXPECT_TRUE(encode(m, {}, &rep).ok());
  std::vector<uint32_t> rank(m.vertex_count());
  for (uint32_t i = 0; i < rank.size(); ++i) rank[rep.vertex_order[i]] = i;
  DecoderView d;
  for (auto [f, rot] : rep.face_order) {
    const auto c = m.face(f);
    for (size_t i = 0; i < c.size(); ++i) d.corners.push_back(rank[c[(rot + i) % c.size()]]);
    d.offsets.push_back(uint32_t(d.corners.size()));
  }
  d.v.resize(3 * rank.size());
  for (uint32_t i = 0; i < rank.size(); ++i)
    for (int k = 0; k < 3; ++k) d.v[3 * size_t{rank[i]} + k] = int64_t(std::lround(m.positions[3 * size_t{i} + k]));
  return d;
}

}  // namespace

// On a lattice cut into triangles along one diagonal every two triangles across an edge form a
// parallelogram: each vertex that a triangle predicts is predicted exactly, and that is most of them.
TEST(Geometry, TriangleParallelogramsPredictALatticeExactly) {
  const uint32_t n = 24;
  Mesh m;
  for (uint32_t i = 0; i <= n; ++i)
    for (uint32_t j = 0; j <= n; ++j) m.positions.insert(m.positions.end(), {float(7 * i + 2 * j), float(5 * j), float(3 * int(i) - 4 * int(j))});
  auto id = [&](uint32_t i, uint32_t j) { return i * (n + 1) + j; };
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t j = 0; j < n; ++j) {
      m.add_face(std::vector<uint32_t>{id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.add_face(std::vector<uint32_t>{id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  const DecoderView d = decoder_view(m);
  const geom::Topology t(uint32_t(m.vertex_count()), d.corners, d.offsets);
  uint32_t by_triangle = 0;
  for (uint32_t r = 0; r < m.vertex_count(); ++r) {
    int64_t p[3];
    const geom::PredictionKind kind = geom::predict<geom::IntDomain>(t, d.v.data(), r, p);
    if (kind != geom::kOneTriangle && kind != geom::kMoreTriangles) continue;
    ++by_triangle;
    EXPECT_EQ(std::vector<int64_t>(p, p + 3), std::vector<int64_t>(d.v.begin() + 3 * r, d.v.begin() + 3 * r + 3)) << r;
  }
  EXPECT_GE(by_triangle, m.vertex_count() * 8 / 10);
  // And so the lossless stream's geometry costs next to nothing (a few bits per boundary vertex).
  EncodeReport rep;
  ASSERT_TRUE(encode(m, {}, &rep).ok());
  EXPECT_LT(rep.bytes_geometry, m.vertex_count() / 2);
}

// On an irregular triangulated surface (random diagonals, jittered positions) the encoder's
// choice of which triangle parallelograms to average, coded per vertex, beats the first alone
// by more than its own bits cost; and both streams decode to the same positions.
TEST(Geometry, ChosenTriangleTermsBeatTheFirstAlone) {
  std::mt19937 rng(21);
  Mesh m = qt::split_quads(rng, qt::torus_grid(48, 32), 1.0);
  std::normal_distribution<float> jitter(0.0f, 0.004f);
  for (float& x : m.positions) x += jitter(rng);
  EncodeOptions opt;
  opt.quantization_bits = 14;
  EncodeReport chosen, first;
  auto a = encode(m, opt, &chosen);
  geom::choose_first_triangle_for_testing(true);
  auto b = encode(m, opt, &first);
  geom::choose_first_triangle_for_testing(false);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(double(chosen.bytes_geometry), 0.97 * double(first.bytes_geometry));
  auto da = decode(a.value()), db = decode(b.value());
  ASSERT_TRUE(da.ok() && db.ok());
  EXPECT_EQ(da.value().positions, db.value().positions);
}

// The polygon continuation x1 + k (x1 - x2) - (x2 - x3) with k = 2 cos(2 pi / n) closes a regular
// n-gon: in one regular polygon in a tilted plane, each corner after the third is predicted from
// the three before it to within the float rounding (the polynomial k is within 1e-14 of cos's).
TEST(Geometry, PolygonContinuationFollowsRegularPolygons) {
  for (uint32_t n = 5; n <= 64; ++n) EXPECT_NEAR(geom::polygon_turn(n), 2 * std::cos(2 * M_PI / n), 1e-14) << n;
  for (uint32_t n = 5; n <= 12; ++n) {
    std::vector<float> p;
    for (uint32_t i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n + 0.3, x = 1000 * std::cos(a), y = 1000 * std::sin(a);
      p.insert(p.end(), {float(x + 50), float(0.6 * y), float(0.8 * y - 20)});
    }
    std::vector<uint32_t> corners(n), offsets = {0, n};
    for (uint32_t i = 0; i < n; ++i) corners[i] = i;
    const geom::Topology t(n, corners, offsets);
    for (uint32_t r = 3; r < n; ++r) {
      double q[3];
      EXPECT_EQ(geom::predict<geom::FloatDomain>(t, geom::FloatsAsDoubles(p), r, q), geom::kPolygon);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(q[k], p[3 * r + k], 0.01) << n << " " << r;
    }
  }
}

namespace {

// Joins random pairs of faces across a shared edge into one polygon (two quads: a hexagon),
// each face at most once: meshes with faces of degree 5 to 10.
Mesh join_faces(std::mt19937& rng, const Mesh& m, double p) {
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> face_of_edge;
  for (uint32_t f = 0; f < m.face_count(); ++f) {
    const auto c = m.face(f);
    for (size_t i = 0; i < c.size(); ++i) face_of_edge[{c[i], c[(i + 1) % c.size()]}] = f;
  }
  std::vector<char> used(m.face_count(), 0);
  qt::Faces out;
  for (uint32_t f = 0; f < m.face_count(); ++f) {
    if (used[f]) continue;
    used[f] = 1;
    const auto c = m.face(f);
    std::vector<uint32_t> poly(c.begin(), c.end());
    if (std::uniform_real_distribution<double>(0, 1)(rng) < p) {
      for (size_t i = 0; i < c.size(); ++i) {
        const uint32_t a = c[i], b = c[(i + 1) % c.size()];
        auto it = face_of_edge.find({b, a});
        if (it == face_of_edge.end() || used[it->second]) continue;
        const auto g = m.face(it->second);
        size_t j = 0;
        while (g[j] != b) ++j;
        poly.clear();
        for (size_t k = 1; k <= c.size(); ++k) poly.push_back(c[(i + k) % c.size()]);  // b ... a
        for (size_t k = 2; k < g.size(); ++k) poly.push_back(g[(j + k) % g.size()]);   // after a, before b
        used[it->second] = 1;
        break;
      }
    }
    out.push_back(poly);
  }
  return qt::make_mesh(uint32_t(m.vertex_count()), out);
}

// Every vertex's prediction, integer and float, from two topologies over the same faces.
void expect_same_predictions(std::mt19937& rng, const geom::Topology& a_lists, const geom::Topology& b_lists, uint32_t nv) {
  std::vector<int64_t> v(3 * size_t{nv});
  for (auto& x : v) x = int64_t(rng() % 100000) - 50000;
  std::vector<float> f(v.size());
  for (auto& x : f) x = std::ldexp(float(rng() % 1000000), int(rng() % 40) - 20);
  for (uint32_t r = 0; r < nv; ++r) {
    int64_t a[3], b[3];
    geom::predict<geom::IntDomain>(a_lists, v.data(), r, a);
    geom::predict<geom::IntDomain>(b_lists, v.data(), r, b);
    ASSERT_EQ(std::vector<int64_t>(a, a + 3), std::vector<int64_t>(b, b + 3)) << "vertex " << r;
    double x[3], y[3];
    geom::predict<geom::FloatDomain>(a_lists, geom::FloatsAsDoubles(f), r, x);
    geom::predict<geom::FloatDomain>(b_lists, geom::FloatsAsDoubles(f), r, y);
    ASSERT_EQ(std::vector<double>(x, x + 3), std::vector<double>(y, y + 3)) << "vertex " << r;
  }
}

}  // namespace

// The decoder predicts from the predictor's corner lists, the encoder from all of them: the
// predictions must be the same for every vertex (integer and float domains), on decoded
// topologies of quads, mixed polygons, holes, several components and shuffled ids; and on a
// closed quad mesh the lists must be well under the full ones (their point).
TEST(Topology, PredictorCornerListsPredictAsAllLists) {
  std::mt19937 rng(75);
  const std::vector<Mesh> meshes = {
      qt::relabel(rng, qt::torus_grid(30, 20)),
      qt::relabel(rng, qt::delete_faces(rng, qt::torus_grid(16, 12), 0.15)),
      qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::cube_grid(6), 0.1), 0.4)),
      qt::relabel(rng, qt::split_quads(rng, qt::cube_grid(4), 1.0)),  // triangles only
      qt::relabel(rng, qt::merge({qt::tube(7, 5), qt::cube_grid(3), qt::random_voxels(rng, 5, 0.4)})),
      qt::random_growth(rng, 8, 120),
      qt::relabel(rng, join_faces(rng, qt::split_quads(rng, qt::torus_grid(20, 14), 0.2), 0.4))};  // up to octagons
  for (size_t i = 0; i < meshes.size(); ++i) {
    auto table = conn::build_edge_table(meshes[i]);
    ASSERT_TRUE(table.ok()) << i;
    auto coded = conn::encode_forward_connectivity(table.value(), nullptr, nullptr);
    ASSERT_TRUE(coded.ok()) << i;
    auto d = conn::decode_forward_connectivity(coded.value(), nullptr);
    ASSERT_TRUE(d.ok()) << d.status().message;
    const auto& dec = d.value();
    const geom::Topology all(dec.vertex_count, dec.corners, dec.offsets);
    const geom::Topology few(dec.vertex_count, dec.corners, dec.offsets, geom::CornerLists::kPredictor);
    EXPECT_EQ(few.lists(), geom::CornerLists::kPredictor);
    expect_same_predictions(rng, all, few, dec.vertex_count);
    EXPECT_EQ(all.listed_corners(), dec.corners.size());
    if (i == 0) EXPECT_LT(2 * few.listed_corners(), all.listed_corners());
    // The lists are a function of the ids alone, decoder order or not: the mesh's own shuffled
    // ids reach the fallbacks' rarer branches (gates decoded after the vertex, faces beyond a
    // gate that predict nothing), through the face-offset path even for quads.
    const Mesh& m = meshes[i];
    const geom::Topology all_own(uint32_t(m.vertex_count()), m.face_indices, m.face_offsets);
    const geom::Topology few_own(uint32_t(m.vertex_count()), m.face_indices, m.face_offsets, geom::CornerLists::kPredictor);
    expect_same_predictions(rng, all_own, few_own, uint32_t(m.vertex_count()));
  }
}

// After the forward decoder only listed vertex pairs are checked for a repeated edge, both
// ways; the decoder lists every new edge between vertices older than its face.
TEST(ManifoldCheck, ListedPairsCatchRepeatedEdgesBothWays) {
  Mesh dup = qt::cube_grid(1);
  dup.add_face(dup.face(0));  // every edge of face 0 now occurs twice
  const geom::Topology t(uint32_t(dup.vertex_count()), dup.face_indices);
  const uint32_t a = dup.face_indices[0], b = dup.face_indices[1];
  const std::pair<uint32_t, uint32_t> forward[] = {{a, b}}, backward[] = {{b, a}};
  EXPECT_TRUE(geom::check_edges(t, forward).has_value());
  EXPECT_TRUE(geom::check_edges(t, backward).has_value());
  // The decoder's lighter lists keep what the check reads: the listed pairs' first vertices.
  const uint32_t firsts[] = {a}, seconds[] = {b};
  const geom::Topology light_a(uint32_t(dup.vertex_count()), dup.face_indices, {}, geom::CornerLists::kPredictor, firsts);
  const geom::Topology light_b(uint32_t(dup.vertex_count()), dup.face_indices, {}, geom::CornerLists::kPredictor, seconds);
  EXPECT_TRUE(light_a.complete(a));
  EXPECT_TRUE(geom::check_edges(light_a, forward).has_value());
  EXPECT_TRUE(geom::check_edges(light_b, backward).has_value());
  const Mesh cube = qt::cube_grid(1);
  const geom::Topology ok(uint32_t(cube.vertex_count()), cube.face_indices);
  EXPECT_FALSE(geom::check_edges(ok, forward).has_value());
  // On real streams the list holds edges of the decoded mesh between existing vertices.
  std::mt19937 rng(74);
  const Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::torus_grid(12, 10), 0.1), 0.5));
  auto table = conn::build_edge_table(m);
  ASSERT_TRUE(table.ok());
  auto coded = conn::encode_forward_connectivity(table.value(), nullptr, nullptr);
  ASSERT_TRUE(coded.ok());
  auto d = conn::decode_forward_connectivity(coded.value(), nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message;
  const geom::Topology dt(d.value().vertex_count, d.value().corners, d.value().offsets);
  EXPECT_GT(d.value().unverified_edges.size(), 0u);
  EXPECT_LT(d.value().unverified_edges.size(), m.face_count());
  for (auto [x, y] : d.value().unverified_edges) {
    uint32_t c;
    EXPECT_TRUE(dt.find_edge(x, y, c) || dt.find_edge(y, x, c)) << x << " " << y;
  }
  EXPECT_FALSE(geom::check_edges(dt, d.value().unverified_edges).has_value());
}

// At a pole (more than core::kPoleEntries corners) the listed pairs are answered from sorted
// neighbours, not a scan each (a wheel's hub with every spoke listed was quadratic): the same
// verdicts, a repeated spoke found in either direction.
TEST(ManifoldCheck, PairsAtAPoleAreCheckedAsElsewhere) {
  const uint32_t d = 200;
  std::vector<uint32_t> corners, offsets{0};
  for (uint32_t i = 0; i < d; ++i) {
    for (uint32_t v : {0u, 1 + i, 1 + (i + 1) % d}) corners.push_back(v);
    offsets.push_back(uint32_t(corners.size()));
  }
  std::vector<std::pair<uint32_t, uint32_t>> spokes, back;
  for (uint32_t i = 0; i < d; ++i) spokes.emplace_back(0, 1 + i), back.emplace_back(1 + i, 0);
  const geom::Topology wheel(d + 1, corners, offsets);
  ASSERT_GT(wheel.corners_of(0).size(), core::kPoleEntries);
  EXPECT_FALSE(geom::check_edges(wheel, spokes).has_value());
  EXPECT_FALSE(geom::check_edges(wheel, back).has_value());
  // One more triangle (0, 5, 9): the hub's edge 0 -> 5 and the edge 9 -> 0 now occur twice.
  for (uint32_t v : {0u, 5u, 9u}) corners.push_back(v);
  offsets.push_back(uint32_t(corners.size()));
  const geom::Topology twice(d + 1, corners, offsets);
  const std::pair<uint32_t, uint32_t> out[] = {{0, 5}}, in[] = {{0, 9}};
  auto a = geom::check_edges(twice, out), b = geom::check_edges(twice, in);
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_EQ(*a, "edge (1, 6) occurs twice");
  EXPECT_EQ(*b, "edge (10, 1) occurs twice");
  EXPECT_TRUE(geom::check_edges(twice, spokes).has_value());
}

TEST(ManifoldCheck, AgreesWithTheEdgeTableChecks) {
  std::mt19937 rng(15);
  auto verdicts_agree = [](const Mesh& m) {
    const geom::Topology t(uint32_t(m.vertex_count()), m.face_indices);
    const bool ours = !geom::check_manifold(t).has_value();
    const bool table = analyze(m).codec_ready;
    return ours == table;
  };
  // Valid: tori, open meshes with holes, several components.
  EXPECT_TRUE(verdicts_agree(qt::torus_grid(5, 6)));
  EXPECT_TRUE(verdicts_agree(qt::delete_faces(rng, qt::cube_grid(4), 0.2)));
  EXPECT_TRUE(verdicts_agree(qt::merge({qt::tube(3, 2), qt::cube_grid(2)})));
  // Two cubes sharing one vertex: two fans.
  Mesh two = qt::merge({qt::cube_grid(1), qt::cube_grid(1)});
  for (uint32_t& v : two.face_indices)
    if (v == 8) v = 0;
  EXPECT_TRUE(verdicts_agree(two));
  EXPECT_TRUE(geom::check_manifold(geom::Topology(uint32_t(two.vertex_count()), two.face_indices)).has_value());
  // A repeated directed edge (one face duplicated).
  Mesh dup = qt::cube_grid(1);
  dup.add_face(dup.face(0));
  EXPECT_TRUE(verdicts_agree(dup));
  EXPECT_TRUE(geom::check_manifold(geom::Topology(uint32_t(dup.vertex_count()), dup.face_indices)).has_value());
  // A degenerate quad.
  Mesh deg = qt::cube_grid(1);
  deg.face_indices[1] = deg.face_indices[0];
  EXPECT_TRUE(geom::check_manifold(geom::Topology(uint32_t(deg.vertex_count()), deg.face_indices)).has_value());
  // Random soups: both must agree on every one.
  for (int i = 0; i < 300; ++i) {
    Mesh m = qt::make_mesh(12, {});
    for (int f = 0; f < 4 + i % 12; ++f) {
      std::vector<uint32_t> q(4);
      for (auto& x : q) x = uint32_t(rng() % 12);
      m.add_face(q);
    }
    if (analyze(m).degenerate_faces) continue;
    EXPECT_TRUE(verdicts_agree(m)) << i;
  }
}

namespace {

// A bumpy plate mirror-symmetric about x = 0 (its two halves exact reflections), shuffled, with
// the mirror plane's vertices on it; positions on a 3-decimal grid.
// A height field on a grid, mirror-symmetric about x = 0 or (symmetric = false) with every
// column's heights drawn alike but independently: the same statistics without the symmetry.
Mesh symmetric_plate(std::mt19937& rng, uint32_t m, uint32_t n, bool symmetric = true) {
  Mesh p = qt::plane_grid(m, n);
  std::vector<float> height((m + 1) * (n + 1));
  for (float& h : height) h = float(int(rng() % 2001) - 1000) / 1000.0f;
  for (uint32_t v = 0; v < p.vertex_count(); ++v) {
    const uint32_t i = v % (m + 1), j = v / (m + 1);  // plane_grid: row-major, (m + 1) per row
    const uint32_t column = symmetric ? std::min(i, m - i) : i;
    p.positions[3 * v] = float(int(2 * i) - int(m)) / 4.0f;
    p.positions[3 * v + 1] = float(j) / 2.0f;
    p.positions[3 * v + 2] = height[j * (m + 1) + column];
  }
  return qt::relabel(rng, p);
}

}  // namespace

TEST(Geometry, MirrorCopiesShrinkSymmetricMeshes) {
  std::mt19937 rng(66);
  for (uint32_t bits : {0u, 14u, 11u}) {
    const Mesh m = symmetric_plate(rng, 24, 17), other = symmetric_plate(rng, 24, 17, false);
    EncodeOptions o6, o3;
    o6.quantization_bits = o3.quantization_bits = bits;
    EncodeReport r6, r3;
    auto e6 = encode(m, o6, &r6), e3 = encode(other, o3, &r3);
    ASSERT_TRUE(e6.ok() && e3.ok());
    auto d6 = decode(e6.value());
    ASSERT_TRUE(d6.ok()) << d6.status().message;
    const double tol = bits ? r6.max_error * 1.0001 + 1e-6 : 0;
    EXPECT_FALSE(io::compare_roundtrip(m, d6.value(), r6, tol).has_value()) << bits;
    EXPECT_EQ(inspect(e6.value()).value().mirror_axis, 1u) << bits;
    EXPECT_EQ(inspect(e3.value()).value().mirror_axis, 0u) << bits;
    // The second vertex of each mirror pair to be decoded next to decoded pairs is a copy
    // (a sixth to a quarter less here; spot 41 % less).
    EXPECT_LT(double(r6.bytes_geometry), 0.90 * double(r3.bytes_geometry)) << bits << ": " << r6.bytes_geometry << " vs " << r3.bytes_geometry;
  }
  // A mesh without symmetry codes no copies.
  Mesh plain = qt::relabel(rng, qt::torus_grid(9, 7));
  for (float& x : plain.positions) x += float(int(rng() % 1000)) / 997.0f;
  EncodeOptions q;
  q.quantization_bits = 14;
  auto e = encode(plain, q);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(inspect(e.value()).value().mirror_axis, 0u);
}

// The mirror index against a map from positions to their first vertex: partners (through
// mirror_of, and the candidates they yield on a grid) agree with many repeated positions,
// positions on the plane, and far more vertices than the index was sized for (its ids and
// table grow: 40 expected, 3,000 added), so tags, growth and repeats are all exercised.
TEST(Geometry, MirrorIndexMatchesAPlainMap) {
  std::mt19937 rng(81);
  const uint32_t m = 59, n = 49;  // a grid of (m + 1) x (n + 1) = 3,000 vertices
  const Mesh grid = qt::relabel(rng, qt::plane_grid(m, n));
  std::vector<uint32_t> corners;
  for (uint32_t f = 0; f < grid.face_count(); ++f)
    for (uint32_t c = grid.face_offsets[f]; c < grid.face_offsets[f + 1]; ++c) corners.push_back(grid.face_indices[c]);
  const uint32_t nv = grid.vertex_count();
  const geom::Topology t(nv, corners);
  for (int round = 0; round < 3; ++round) {
    // Few distinct values per axis: most positions repeat or mirror another (sum 10 on x).
    std::vector<int64_t> pos(3 * size_t{nv});
    for (auto& x : pos) x = int64_t(rng() % (round == 0 ? 11 : 4)) + (round == 2 ? 1000000007ll : 0);
    const geom::Mirror mirror{0, 10 + (round == 2 ? 2 * 1000000007ll : 0)};
    geom::IntVector<int64_t> v(pos);
    geom::MirrorIndex index(mirror, 40);
    std::map<std::array<int64_t, 3>, uint32_t> first;  // position -> its first vertex
    std::vector<uint32_t> partner(nv, geom::MirrorIndex::kNone);
    auto key = [&](uint32_t r, bool reflected) {
      std::array<int64_t, 3> k{pos[3 * r], pos[3 * r + 1], pos[3 * r + 2]};
      if (reflected) k[0] = mirror.sum - k[0];
      return k;
    };
    auto partner_of = [&](uint32_t r) { return partner[first.at(key(r, false))]; };
    for (uint32_t r = 0; r < nv; ++r) {
      // Candidates by their definition (mirror.h), from the map's partners.
      std::vector<uint32_t> want;
      const auto cs = t.corners_of(r);
      for (uint32_t i = 0; i < cs.size() && want.empty(); ++i)
        for (uint32_t nb : {t.at(t.next(cs[i])), t.at(t.prev(cs[i]))}) {
          if (nb >= r || !want.empty()) continue;
          const uint32_t pn = partner_of(nb);
          if (pn == geom::MirrorIndex::kNone) continue;
          for (uint32_t c : t.corners_of(pn))
            for (uint32_t x : {t.at(t.next(c)), t.at(t.prev(c))})
              if (x < r && std::find(want.begin(), want.end(), x) == want.end()) want.push_back(x);
        }
      ASSERT_EQ(index.candidates(t, r), want) << round << " " << r;
      const auto at = first.find(key(r, true));
      ASSERT_EQ(index.mirror_of(v, r), at == first.end() ? geom::MirrorIndex::kNone : at->second) << round << " " << r;
      if (first.emplace(key(r, false), r).second) {
        const auto m = first.find(key(r, true));  // r itself on the plane
        if (m != first.end()) partner[r] = m->second, partner[m->second] = r;
      }
      index.add(v, r);
    }
  }
}

// The encoder skips its pass without mirror copies where an estimate says the copies win by
// 6 % or more; its choice must be the one that coding both ways makes, byte for byte: on
// symmetric plates (quantized and decimal grids), igl_face (a symmetric scan) and a
// subdivision surface whose copies cost more than they save (1.76x larger with them).
TEST(Geometry, MirrorEstimateChoosesAsCodingBothWays) {
  std::mt19937 rng(67);
  std::vector<std::pair<std::string, Mesh>> meshes;
  meshes.emplace_back("plate", symmetric_plate(rng, 140, 101));
  for (const char* name : {"igl_face", "osd_hbr_catmark_chaikin0_level4"}) {
    auto obj = io::read_obj(std::string(QZ_CORPUS_DIR "/") + name + ".obj");
    ASSERT_TRUE(obj.ok()) << "corpus not found at " QZ_CORPUS_DIR;
    meshes.emplace_back(name, std::move(obj.value().mesh));
  }
  int skipped = 0;
  for (const auto& [name, m] : meshes)
    for (uint32_t bits : {14u, 11u, 0u})
      for (geom::TableUse tables : {geom::TableUse::kNo, geom::TableUse::kUnlessLarger}) {
        SCOPED_TRACE(name + ", bits " + std::to_string(bits) + (tables == geom::TableUse::kNo ? "" : ", tables"));
        std::vector<uint8_t> coded[2];
        geom::GeometryChoice choice[2];
        for (int exact = 0; exact < 2; ++exact) {
          geom::Topology t(uint32_t(m.vertex_count()), m.face_indices, m.face_offsets);
          coded[exact] = exact ? geom::encode_geometry_choosing_mirror_exactly(m.positions, t, bits, &choice[exact], tables)
                               : geom::encode_geometry(m.positions, t, bits, &choice[exact], {}, tables);
        }
        ASSERT_EQ(coded[0].size(), coded[1].size());
        EXPECT_EQ(coded[0], coded[1]);
        // The mirror field: after mode, bits and box (quantized) or mode and decimals.
        const size_t at = bits ? 18 : 2;
        skipped += coded[0][0] != uint8_t(geom::Mode::kFloat) && coded[0][at] != 0 && coded[0].size() >= 4096;
      }
  EXPECT_GE(skipped, 8);  // the estimate decided most of these (the plate's and the face's)
}

namespace {

// find_mirror as first written: every vertex's key sorted, each sample's reflection searched.
geom::Mirror mirror_by_sorting_all(const std::vector<int64_t>& v) {
  using Key = std::array<int64_t, 3>;
  const size_t n = v.size() / 3;
  geom::Mirror best;
  if (n < 16) return best;
  std::vector<Key> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  std::sort(keys.begin(), keys.end());
  const size_t stride = std::max<size_t>(1, n / 4096);
  size_t samples = 0;
  for (size_t i = 0; i < n; i += stride) ++samples;
  size_t best_count = samples / 10;
  for (int a = 0; a < 3; ++a) {
    int64_t lo = v[a], hi = v[a];
    for (size_t i = 0; i < n; ++i) lo = std::min(lo, v[3 * i + a]), hi = std::max(hi, v[3 * i + a]);
    size_t count = 0;
    for (size_t i = 0; i < n; i += stride) {
      Key k{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
      if (2 * k[a] == lo + hi) continue;
      k[a] = lo + hi - k[a];
      count += std::binary_search(keys.begin(), keys.end(), k);
    }
    if (count > best_count) best_count = count, best = {a, lo + hi};
  }
  return best;
}

}  // namespace

// The encoder's mirror search looks the sample's reflections up instead of sorting every
// vertex: the same choice, on symmetric, partly symmetric and asymmetric point sets, sampled
// (more than 4096 points) or not, in both integer widths.
TEST(Geometry, MirrorSearchChoosesAsTheFullSortDoes) {
  std::mt19937 rng(71);
  int chosen = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const size_t n = trial % 3 == 0 ? 9000 + rng() % 4000 : 20 + rng() % 600;
    const int axis = int(rng() % 3);
    const int share = int(rng() % 5);  // 0: none mirrored ... 4: all
    const int64_t range = trial % 2 ? 16 : 1 << 20;  // small grids: collisions and repeats
    std::vector<int64_t> v;
    while (v.size() < 3 * n) {
      int64_t p[3];
      for (int64_t& x : p) x = int64_t(rng() % uint64_t(range));
      v.insert(v.end(), p, p + 3);
      if (v.size() < 3 * n && int(rng() % 4) < share) {
        p[axis] = range - 1 - p[axis];  // the box is [0, range - 1] once both ends occur
        v.insert(v.end(), p, p + 3);
      }
    }
    for (int a = 0; a < 3; ++a) v[a] = 0, v[3 + a] = range - 1;
    const geom::Mirror want = mirror_by_sorting_all(v);
    const geom::Mirror got = geom::find_mirror(geom::IntVector<int64_t>(v));
    EXPECT_EQ(got.axis, want.axis) << trial;
    EXPECT_EQ(got.sum, want.sum) << trial;
    std::vector<int32_t> narrow(v.begin(), v.end());
    const geom::Mirror got32 = geom::find_mirror(geom::IntVector<int32_t>(narrow));
    EXPECT_EQ(got32.axis, want.axis) << trial;
    EXPECT_EQ(got32.sum, want.sum) << trial;
    chosen += want.axis >= 0;
  }
  EXPECT_GT(chosen, 10);  // the sets do exercise both outcomes
  EXPECT_LT(chosen, 55);
}

TEST(Geometry, ForgedMirrorFieldsAreRejectedOrValid) {
  std::mt19937 rng(67);
  const Mesh m = symmetric_plate(rng, 12, 9);
  EncodeOptions o;
  o.quantization_bits = 12;
  auto e = encode(m, o);
  ASSERT_TRUE(e.ok());
  auto c = read_container(e.value());
  ASSERT_TRUE(c.ok());
  const std::vector<uint8_t> geo(c.value().sections[1].bytes.begin(), c.value().sections[1].bytes.end());
  ASSERT_EQ(geo[0], 1);    // quantized
  ASSERT_EQ(geo[18], 1);   // mirror about x: the field after mode, bits, box
  auto with_geometry = [&](std::vector<uint8_t> g) {
    std::vector<Section> s = c.value().sections;
    s[1].bytes = g;
    return decode(write_container(s, c.value().major, c.value().minor));
  };
  std::vector<uint8_t> bad = geo;
  bad[18] = 4;  // no such axis
  EXPECT_FALSE(with_geometry(bad).ok());
  bad = geo;
  bad[19] = 0xfe, bad.insert(bad.begin() + 20, {0xff, 0xff, 0x7f});  // a plane far off the grid
  EXPECT_FALSE(with_geometry(bad).ok());
  // Random forgeries of the section: an error, or a mesh with every index valid.
  const int rejected = qt::forged_sweep(rng, e.value(), SectionId::kGeometry, 2000, [&](const Mesh& d, const auto&) {
    ASSERT_EQ(d.vertex_count(), m.vertex_count());
    for (float x : d.positions) ASSERT_TRUE(std::isfinite(x));
  });
  EXPECT_GT(rejected, 200);
}

// Format 7's bypass bit stream: fields of 0..32 bits come back as written; past the end the
// reader yields zeros and counts every invented bit.
TEST(Geometry, BypassBitsComeBackAndCountOverruns) {
  std::mt19937 rng(71);
  std::vector<std::pair<uint32_t, int>> fields;
  entropy::BitWriter w;
  for (int i = 0; i < 5000; ++i) {
    const int n = int(rng() % 33);
    const uint32_t v = uint32_t(rng()) & entropy::BitWriter::mask(n);
    fields.emplace_back(v, n);
    w.put(v | (n < 32 ? uint32_t(rng()) << n : 0), n);  // bits above n are ignored
  }
  const std::vector<uint8_t> bytes = w.finish();
  entropy::BitReader r(bytes);
  uint64_t total = 0;
  for (auto [v, n] : fields) {
    ASSERT_EQ(r.get(n), v) << n;
    total += n;
  }
  EXPECT_EQ(r.bits_read(), total);
  EXPECT_EQ((total + 7) / 8, bytes.size());
  EXPECT_EQ(r.overrun_bits(), 0u);
  const uint32_t pad = uint32_t(8 * bytes.size() - total);
  EXPECT_EQ(r.get(int(pad)), 0u);  // the padding of the last byte is zero and not an overrun
  EXPECT_EQ(r.overrun_bits(), 0u);
  EXPECT_EQ(r.get(13), 0u);
  EXPECT_EQ(r.overrun_bits(), 13u);
}

// Adaptive or table residuals: the bypass stream, and the table stream, must be exactly what
// the residuals read.
TEST(Geometry, BypassStreamIsCheckedToTheByte) {
  std::mt19937 rng(73);
  // Large enough for coded lossless positions, tables and all, to beat raw ones.
  Mesh m = qt::relabel(rng, qt::torus_grid(36, 30));
  for (float& x : m.positions) x += float(rng() % 1000) * 1e-4f;
  for (const ResidualCoding residuals : {ResidualCoding::kAdaptive, ResidualCoding::kTables})
  for (uint32_t bits : {0u, 14u}) {
    SCOPED_TRACE(residuals == ResidualCoding::kTables ? "tables" : "adaptive");
    EncodeOptions o;
    o.quantization_bits = bits;
    o.residual_coding = residuals;
    EncodeReport rep;
    auto e = encode(m, o, &rep);
    ASSERT_TRUE(e.ok());
    ASSERT_NE(rep.geometry_mode, uint32_t(geom::Mode::kRaw));
    auto info = inspect(e.value());
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info.value().residual_tables, residuals == ResidualCoding::kTables);
    auto c = read_container(e.value());
    ASSERT_TRUE(c.ok());
    ASSERT_EQ(c.value().major, kFormatMajor);
    const std::vector<uint8_t> geo(c.value().sections[1].bytes.begin(), c.value().sections[1].bytes.end());
    auto with_geometry = [&](std::vector<uint8_t> g) {
      std::vector<Section> s = c.value().sections;
      s[1].bytes = g;
      return decode(write_container(s, c.value().major, c.value().minor));
    };
    ASSERT_TRUE(with_geometry(geo).ok());
    std::vector<uint8_t> cut(geo.begin(), geo.end() - 1);  // the bypass stream's last byte gone
    auto d = with_geometry(cut);
    ASSERT_FALSE(d.ok()) << bits;
    EXPECT_EQ(d.status().code, Error::kTruncated) << d.status().message;
    std::vector<uint8_t> longer = geo;
    longer.push_back(0);  // a byte nobody reads
    EXPECT_FALSE(with_geometry(longer).ok()) << bits;
    // Random forgeries: an error, or a mesh of finite (quantized) or any (lossless) floats with
    // every vertex there.
    const int rejected = qt::forged_sweep(rng, e.value(), SectionId::kGeometry, 1000, [&](const Mesh& dm, const auto&) {
      ASSERT_EQ(dm.vertex_count(), m.vertex_count());
      if (bits)
        for (float x : dm.positions) ASSERT_TRUE(std::isfinite(x));
    });
    EXPECT_GT(rejected, 100) << bits;
  }
}

// Decimal grids are decoded in int32 first and again in int64 only if a value does not fit:
// a mesh on a 3-decimal grid with one or a few vertices at 3e6 (3e9 grid steps) comes back bit
// for bit, as does one whose values all fit.
TEST(Geometry, DecimalGridsBeyondInt32ComeBackExactly) {
  std::mt19937 rng(73);
  for (int big : {0, 1, 5}) {
    Mesh m = qt::relabel(rng, qt::torus_grid(11, 9));
    for (float& x : m.positions) x = float(double(rng() % 4000000) / 1000.0);  // on the grid
    for (int i = 0; i < big; ++i)
      for (int k = 0; k < 3; ++k) m.positions[3 * (7 * i + 3) + k] = 3000000.0f + float(i);
    EncodeReport r;
    auto e = encode(m, EncodeOptions{}, &r);
    ASSERT_TRUE(e.ok()) << e.status().message;
    EXPECT_EQ(r.geometry_mode, uint32_t(geom::Mode::kDecimal)) << big;
    EXPECT_EQ(r.decimals, 3u) << big;
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok()) << d.status().message;
    EXPECT_FALSE(io::compare_roundtrip(m, d.value(), r, 0).has_value()) << big;
  }
}

// Isolated vertices near the surface (a scan's loose points) are numbered by their nearest
// referenced vertex and predicted from it (FORMAT.md 6.1 step 0): far cheaper than from the
// vertex before, and they come back exactly.
TEST(Geometry, IsolatedPointsNearTheSurfaceArePredictedByAnchors) {
  std::mt19937 rng(12);
  const Mesh surface = qt::split_quads(rng, qt::torus_grid(40, 24), 1.0);
  Mesh m = surface;
  std::uniform_int_distribution<uint32_t> pick(0, uint32_t(surface.vertex_count()) - 1);
  std::uniform_real_distribution<float> near(-0.02f, 0.02f);
  constexpr uint32_t kPoints = 300;
  for (uint32_t i = 0; i < kPoints; ++i) {
    const uint32_t v = pick(rng);
    for (int k = 0; k < 3; ++k) m.positions.push_back(surface.positions[3 * size_t{v} + k] + near(rng));
  }
  m = qt::relabel(rng, m);  // the loose points among the others in the file
  for (uint32_t bits : {0u, 14u}) {
    SCOPED_TRACE(bits);
    EncodeOptions opt;
    opt.quantization_bits = bits;
    EncodeReport with, without;
    auto e = encode(m, opt, &with);
    auto s = encode(surface, opt, &without);
    ASSERT_TRUE(e.ok() && s.ok());
    // Far apart, each point predicted from the one before costs ~3 x 11 bits at 14 bits; from
    // its anchor, a gap and three small residuals.
    const double per_point = 8.0 * double(with.bytes_geometry - without.bytes_geometry) / kPoints;
    if (bits) EXPECT_LT(per_point, 26.0);
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok()) << d.status().message;
    EXPECT_EQ(d.value().vertex_count(), m.vertex_count());
    const auto diff = io::compare_roundtrip(m, d.value(), with, bits ? with.max_error * 1.0001 + 1e-6 : 0);
    EXPECT_FALSE(diff.has_value()) << *diff;
  }
}

// Shared residual models (coding bit 3): the encoder codes a small mesh both ways and keeps
// the smaller, in every geometry mode; either way decodes exactly; a mesh beyond
// kSharedModelsUpTo vertices, or one with residual tables, never shares; the bit beside the
// tables' bit is corrupt.
namespace {
// A testing choice of the encoder (shared models, plane residuals) forced for a scope.
using Chooser = void (*)(geom::SharedModels);
struct Force {
  Force(Chooser choose, geom::SharedModels s) : choose(choose) { choose(s); }
  ~Force() { choose(geom::SharedModels::kSmaller); }
  Chooser choose;
};
struct Coded {
  std::vector<uint8_t> bytes;
  StreamInfo info;
};
Coded code_and_check(const Mesh& m, const EncodeOptions& o) {
  EncodeReport rep;
  auto e = encode(m, o, &rep);
  EXPECT_TRUE(e.ok());
  if (!e.ok()) return {};
  auto d = decode(e.value());
  EXPECT_TRUE(d.ok()) << (d.ok() ? "" : d.status().message);
  if (d.ok() && o.quantization_bits == 0) EXPECT_FALSE(io::compare_roundtrip(m, d.value(), rep).has_value());
  return {e.value(), inspect(e.value()).value()};
}
// m coded with the choice forced off, forced on, and left to the encoder.
struct ThreeWays {
  Coded never, always, chosen;
};
ThreeWays code_three_ways(const Mesh& m, const EncodeOptions& o, Chooser choose) {
  ThreeWays c;
  {
    const Force f(choose, geom::SharedModels::kNever);
    c.never = code_and_check(m, o);
  }
  {
    const Force f(choose, geom::SharedModels::kAlways);
    c.always = code_and_check(m, o);
  }
  c.chosen = code_and_check(m, o);
  return c;
}
}  // namespace

TEST(Geometry, SharedModelsAreKeptWhereSmaller) {
  std::mt19937 rng(31);
  // A small irregular triangle mesh (sharing pays) and a small regular quad grid, whose x, y and
  // z residuals differ (sharing may not): 3-decimal values, so lossless codes a decimal grid.
  Mesh tris = qt::relabel(rng, qt::split_quads(rng, qt::jittered_torus(rng, 14, 0.3), 1.0));
  Mesh quads = qt::relabel(rng, qt::torus_grid(20, 12));
  for (Mesh* m : {&tris, &quads})
    for (float& x : m->positions) x = std::round(x * 1000.0f) / 1000.0f;
  int shared_kept = 0;
  for (const Mesh* m : {&tris, &quads})
  for (uint32_t bits : {0u, 11u, 14u}) {
    SCOPED_TRACE(std::to_string(bits) + (m == &tris ? " tris" : " quads"));
    EncodeOptions o;
    o.quantization_bits = bits;
    const auto [never, always, chosen] = code_three_ways(*m, o, geom::choose_shared_models_for_testing);
    EXPECT_FALSE(never.info.residual_models_shared);
    if (always.info.geometry_mode != 0) EXPECT_TRUE(always.info.residual_models_shared);
    EXPECT_EQ(chosen.info.bytes_geometry, std::min(never.info.bytes_geometry, always.info.bytes_geometry));
    shared_kept += chosen.info.residual_models_shared;
  }
  EXPECT_GE(shared_kept, 2);  // the triangles at least (2-10 % on such meshes)

  // Beyond kSharedModelsUpTo vertices, and with tables, the encoder does not try them.
  Mesh big = qt::torus_grid(100, 90);
  ASSERT_GT(big.vertex_count(), geom::kSharedModelsUpTo);
  EncodeOptions o;
  o.quantization_bits = 14;
  o.part_faces = 0;
  EXPECT_FALSE(code_and_check(big, o).info.residual_models_shared);
  o.residual_coding = ResidualCoding::kTables;
  const Coded tables = code_and_check(tris, o);
  EXPECT_TRUE(tables.info.residual_tables);
  EXPECT_FALSE(tables.info.residual_models_shared);

  // The bit beside the tables' bit: corrupt, named.
  auto c = read_container(tables.bytes);
  ASSERT_TRUE(c.ok());
  std::vector<Section> s = c.value().sections;
  std::vector<uint8_t> g(s[1].bytes.begin(), s[1].bytes.end());
  const size_t at = 1 + 1 + 16 + 1;  // mode, bits, box, mirror field (off)
  ASSERT_EQ(g[at] & 1, 1);
  g[at] |= geom::kSharedModelsBit;
  s[1].bytes = g;
  auto d = decode(write_container(s, c.value().major, c.value().minor));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code, Error::kCorrupt);
  EXPECT_NE(d.status().message.find("shared residual models with residual tables"), std::string::npos) << d.status().message;
}

// Plane residuals (coding bit 4, FORMAT.md 6.8): on a surface sampled irregularly along itself
// (a scan's triangles) the encoder keeps them, at least 3 % smaller than without, in both
// integer modes; forced on or off any mesh decodes exactly (lossless) or within the bound; the
// chosen coding is never larger than without, and with them at least 0.5 % smaller (a small
// section); the stream says minor version 7.
TEST(Geometry, PlaneResidualsAreKeptWhereSmaller) {
  std::mt19937 rng(47);
  Mesh scan = qt::relabel(rng, qt::split_quads(rng, qt::surface_jittered_torus(rng, 70, 0.45), 1.0));
  Mesh quads = qt::relabel(rng, qt::jittered_torus(rng, 30, 0.05));
  for (Mesh* m : {&scan, &quads})
    for (float& x : m->positions) x = std::round(x * 10000.0f) / 10000.0f;  // a 4-decimal grid
  for (const Mesh* m : {&scan, &quads})
    for (uint32_t bits : {0u, 12u, 14u}) {
      SCOPED_TRACE(std::to_string(bits) + (m == &scan ? " scan" : " quads"));
      EncodeOptions o;
      o.quantization_bits = bits;
      const auto [never, always, chosen] = code_three_ways(*m, o, geom::choose_plane_residuals_for_testing);
      ASSERT_EQ(chosen.info.geometry_mode, bits ? 1u : 3u);  // the integer modes
      EXPECT_FALSE(never.info.residual_plane);
      EXPECT_TRUE(always.info.residual_plane);
      EXPECT_EQ(always.info.format_minor, 7u);
      // (The model set is chosen without plane residuals, then the plane tried with it.)
      EXPECT_LE(chosen.info.bytes_geometry, never.info.bytes_geometry);
      if (chosen.info.residual_plane) EXPECT_LT(1000 * chosen.info.bytes_geometry, 995 * never.info.bytes_geometry);
      EXPECT_EQ(chosen.info.format_minor, chosen.info.residual_plane ? 7u : 0u);
      if (m == &scan) {
        EXPECT_TRUE(chosen.info.residual_plane);
        EXPECT_LT(100 * chosen.info.bytes_geometry, 97 * never.info.bytes_geometry)
            << chosen.info.bytes_geometry << " against " << never.info.bytes_geometry;
      }
    }
  // With residual tables (the large meshes' coding) as well.
  EncodeOptions o;
  o.quantization_bits = 14;
  o.residual_coding = ResidualCoding::kTables;
  const Force f(geom::choose_plane_residuals_for_testing, geom::SharedModels::kAlways);
  const Coded tables = code_and_check(scan, o);
  EXPECT_TRUE(tables.info.residual_tables);
  EXPECT_TRUE(tables.info.residual_plane);

  // Forged plane sections, quantized and decimal: an error, or a mesh of the declared size
  // with finite positions.
  Mesh small = qt::relabel(rng, qt::split_quads(rng, qt::surface_jittered_torus(rng, 16, 0.45), 1.0));
  for (float& x : small.positions) x = std::round(x * 10000.0f) / 10000.0f;
  for (uint32_t bits : {0u, 12u}) {
    EncodeOptions so;
    so.quantization_bits = bits;
    const Coded c = code_and_check(small, so);
    ASSERT_TRUE(c.info.residual_plane);
    const int rejected = qt::forged_sweep(rng, c.bytes, SectionId::kGeometry, 1000, [&](const Mesh& d, const auto&) {
      ASSERT_EQ(d.vertex_count(), small.vertex_count());
      for (float x : d.positions) ASSERT_TRUE(std::isfinite(x));
    });
    EXPECT_GT(rejected, 100);
  }
}

// The float mode has no plane residuals: the bit there is corrupt, named; so is a bit above it.
TEST(Geometry, PlaneResidualsBitOutsideTheIntegerModesIsCorrupt) {
  std::mt19937 rng(48);
  Mesh m = qt::surface_jittered_torus(rng, 12, 0.3);  // full float values: the float mode
  EncodeOptions o;
  o.part_faces = 0;
  auto e = encode(m, o);
  ASSERT_TRUE(e.ok());
  ASSERT_EQ(inspect(e.value()).value().geometry_mode, 2u);
  auto c = read_container(e.value());
  ASSERT_TRUE(c.ok());
  for (uint8_t bit : {geom::kPlaneResidualsBit, uint8_t(32)}) {
    std::vector<Section> s = c.value().sections;
    std::vector<uint8_t> g(s[1].bytes.begin(), s[1].bytes.end());
    g[1] |= bit;  // mode 2: the coding byte follows the mode
    s[1].bytes = g;
    auto d = decode(write_container(s, c.value().major, 7));
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.status().code, Error::kCorrupt);
    EXPECT_NE(d.status().message.find(bit == 32 ? "unknown residual coding" : "plane residuals in the float mode"),
              std::string::npos) << d.status().message;
  }
}

// The plane's arithmetic at its bounds: to_plane and from_plane are inverse for residuals up to
// the coder's 2^62 and normals of +-2^15 in every orientation, rounding halves away from zero.
TEST(Geometry, PlaneResidualsInvertAtTheirBounds) {
  using geom::PlaneFrame;
  EXPECT_EQ(geom::plane_detail::rounded_quotient(5, 2), 3);
  EXPECT_EQ(geom::plane_detail::rounded_quotient(-5, 2), -3);
  EXPECT_EQ(geom::plane_detail::rounded_quotient(5, -2), -3);
  EXPECT_EQ(geom::plane_detail::rounded_quotient(7, 3), 2);
  std::mt19937_64 rng(49);
  const int64_t big = int64_t{1} << 61;
  const int64_t values[] = {0, 1, -1, 1000, -(int64_t{1} << 40), (int64_t{1} << 40) - 1, big, -big};
  const int64_t normals[] = {0, 1, -1, 1 << 15, -(1 << 15), 12345};
  for (int k = 0; k < 3; ++k)
    for (int64_t nk : normals) {
      if (nk == 0) continue;
      PlaneFrame f;
      f.on = true;
      f.order[0] = k == 0 ? 1 : 0, f.order[1] = k == 2 ? 1 : 2, f.order[2] = k;
      f.n[k] = nk;
      f.n[f.order[0]] = normals[rng() % 6], f.n[f.order[1]] = normals[rng() % 6];
      for (int64_t a : values)
        for (int64_t b : values) {
          const int64_t e[3] = {a, b, values[rng() % 8]};
          int64_t coded[3], back[3];
          geom::to_plane(f, e, coded);
          geom::from_plane(f, coded, back);
          for (int x = 0; x < 3; ++x) EXPECT_EQ(back[x], e[x]);
          // The predicted coordinate moves by at most the other two's magnitudes (|n_k| largest
          // in use; here any), and not at all beyond 2^40.
          const int64_t moved = e[f.order[2]] - coded[2];
          if (std::max(std::llabs(e[f.order[0]]), std::llabs(e[f.order[1]])) >= (int64_t{1} << 40)) EXPECT_EQ(moved, 0);
        }
    }
}
