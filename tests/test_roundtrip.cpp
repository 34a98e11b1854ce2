// Round trips with topological comparison: fixed shapes, random campaigns by category, and
// every pure-quad manifold mesh of ../shared/corpus. Handle records must be 2g per component.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "quadzip/analysis.h"
#include "quadzip/io.h"
#include "stream/container.h"
#include "core/byte_io.h"
#include "geometry/topology.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// Encodes in `format`, decodes, compares exactly; returns the stream's facts.
StreamInfo expect_roundtrip(const Mesh& m, const std::string& what, uint32_t format = kFormatMajor,
                            uint32_t bits = 0, ResidualCoding residuals = ResidualCoding::kAuto) {
  EncodeReport rep;
  EncodeOptions opt;
  opt.format = format;
  opt.quantization_bits = bits;
  opt.residual_coding = residuals;
  auto enc = encode(m, opt, &rep);
  EXPECT_TRUE(enc.ok()) << what << ": " << (enc.ok() ? "" : enc.status().message);
  if (!enc.ok()) return {};
  EXPECT_EQ(rep.format, format) << what << ": fell back: " << rep.fallback_reason;
  auto dec = decode(enc.value());
  EXPECT_TRUE(dec.ok()) << what << " (format " << format << "): " << (dec.ok() ? "" : dec.status().message);
  if (!dec.ok()) return {};
  // Quantized: within the guaranteed half step, plus the float rounding of the decoded value.
  float extent = 0;
  for (size_t i = 0; i < m.positions.size(); ++i) extent = std::max(extent, std::fabs(m.positions[i]));
  const double tol = bits ? rep.max_error + 2 * double(extent) * 0x1p-24 : 0;
  EXPECT_TRUE(bits == 0 || rep.max_error > 0 || extent == 0) << what;
  auto diff = io::compare_roundtrip(m, dec.value(), rep, tol);
  EXPECT_FALSE(diff.has_value()) << what << " (format " << format << ", " << bits << " bits): " << diff.value_or("");
  auto info = inspect(enc.value());
  EXPECT_TRUE(info.ok()) << what;
  if (!info.ok()) return {};
  EXPECT_EQ(info.value().format_major, format);
  EXPECT_EQ(info.value().faces, m.face_count());
  return info.value();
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
  size_t bytes_v1 = 0, bytes_v13 = 0;
  void print(const char* name) const {
    std::printf("[campaign] %-24s meshes %5d  V %8lld  F %8lld  handles(v1) %5lld  max genus %2lld"
                "  connectivity v1 %7zu B  v13 %7zu B\n",
                name, meshes, vertices, faces, handles, max_genus, bytes_v1, bytes_v13);
  }
};

// Polygon meshes: lossless and quantized, adaptive and table residuals round-trip, with the
// same connectivity whatever the geometry; format 1 refuses them.
void polygon_check(Tally& t, const Mesh& m, const std::string& what) {
  if (m.face_count() == 0) return;
  const StreamInfo v13 = expect_roundtrip(m, what);
  expect_roundtrip(m, what, kFormatMajor, 1 + t.meshes % 30);
  const StreamInfo tables = expect_roundtrip(m, what, kFormatMajor, 0, ResidualCoding::kTables);
  expect_roundtrip(m, what, kFormatMajor, 1 + (t.meshes + 7) % 30, ResidualCoding::kTables);
  EXPECT_EQ(v13.bytes_connectivity, tables.bytes_connectivity) << what;
  EncodeOptions thesis;
  thesis.format = kThesisFormat;
  if (v13.polygons) EXPECT_EQ(encode(m, thesis).status().code, Error::kNotQuad) << what;
  ++t.meshes, t.vertices += m.vertex_count(), t.faces += m.face_count();
  t.bytes_v13 += v13.bytes_connectivity;
}

// Every format must round-trip, lossless and quantized; format 1 must write exactly 2g handle
// records.
void campaign_check(Tally& t, const Mesh& m, const std::string& what) {
  if (m.face_count() == 0) return;
  const StreamInfo v13 = expect_roundtrip(m, what);
  expect_roundtrip(m, what, kFormatMajor, 1 + t.meshes % 30);
  expect_roundtrip(m, what, kFormatMajor, 0, ResidualCoding::kTables);
  expect_roundtrip(m, what, kFormatMajor, 1 + (t.meshes + 7) % 30, ResidualCoding::kTables);
  const StreamInfo v1 = expect_roundtrip(m, what, kThesisFormat);
  EXPECT_EQ((long long)v1.handles, twice_genus(m)) << what << ": handle records != 2g";
  ++t.meshes, t.vertices += m.vertex_count(), t.faces += m.face_count(), t.handles += v1.handles;
  t.bytes_v1 += v1.bytes_connectivity, t.bytes_v13 += v13.bytes_connectivity;
  for (double g : analyze(m).component_genus) t.max_genus = std::max(t.max_genus, (long long)g);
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
  for (uint32_t f : {kThesisFormat, kFormatMajor}) expect_roundtrip(m, "cube + 5 isolated", f);
  expect_roundtrip(m, "cube + 5 isolated", kFormatMajor, 12);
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

TEST(RoundTrip, RandomPolygonMeshesWithTriangles) {
  std::mt19937 rng(8);
  Tally t;
  for (int i = 0; i < 200; ++i) {
    Mesh base = i % 4 == 0   ? qt::random_voxels(rng, 3 + i % 3, 0.5)
                : i % 4 == 1 ? qt::delete_faces(rng, qt::torus_grid(4 + i % 7, 5), 0.15)
                : i % 4 == 2 ? qt::merge({qt::tube(3 + i % 5, 2), qt::cube_grid(2)})
                             : qt::random_growth(rng, 6, 12 + i % 40);
    Mesh m = qt::relabel(rng, qt::split_quads(rng, base, 0.05 + 0.9 * ((i * 29) % 100) / 100.0));
    polygon_check(t, m, "polygons " + std::to_string(i));
  }
  t.print("triangles + quads");
}

// All-triangle meshes with holes, shuffled: many splits, whose third vertex lies just behind
// the gate. The encoder codes mixed meshes both ways and keeps the smaller: on these the
// header's two-way flag must be set (its backward walk wins), on pure quads never.
TEST(RoundTrip, TwoWayTargetsPayOnTriangleMeshes) {
  std::mt19937 rng(61);
  auto two_way = [](const std::vector<uint8_t>& stream) {
    auto c = read_container(stream);
    EXPECT_TRUE(c.ok());
    core::ByteReader r(c.value().sections[0].bytes);
    r.varint();  // vertices
    return (r.varint() & 2) != 0;
  };
  int chosen = 0;
  for (int i = 0; i < 30; ++i) {
    const Mesh base = i % 2 ? qt::delete_faces(rng, qt::torus_grid(10 + i, 8 + i % 5), 0.05)
                            : qt::cube_grid(3 + i % 6);
    const Mesh m = qt::relabel(rng, qt::split_quads(rng, base, 1.0));
    const std::string what = "triangles " + std::to_string(i);
    expect_roundtrip(m, what);
    chosen += two_way(encode(m).value());
    EXPECT_FALSE(two_way(encode(qt::relabel(rng, base)).value())) << what;
  }
  std::printf("[two-way] triangle meshes: two-way targets on %d of 30\n", chosen);
  EXPECT_GE(chosen, 27);
}

// A triangle's decisions read the degrees of the boundary vertices a P or an N would close
// onto (format 13). Connectivity bytes at 14 bits measured when they came in, against the
// earlier contexts' (session 15: 5,556, 8,945, 5,494, 16,397 B); 1 % of slack for model drift.
TEST(RoundTrip, TriangleScansKeepTheirConnectivityCost) {
  const std::pair<const char*, double> measured[] = {
      {"igl_face", 4400}, {"alec_horse", 8405}, {"draco_bun_zipper", 5083}, {"alec_nefertiti", 15685}};
  for (const auto& [name, bytes] : measured) {
    auto obj = io::read_obj(std::string(QZ_CORPUS_DIR "/") + name + ".obj");
    ASSERT_TRUE(obj.ok()) << "corpus not found at " QZ_CORPUS_DIR;
    EncodeOptions opt;
    opt.quantization_bits = 14;
    auto enc = encode(obj.value().mesh, opt);
    ASSERT_TRUE(enc.ok()) << name;
    auto info = inspect(enc.value());
    ASSERT_TRUE(info.ok()) << name;
    EXPECT_LE(double(info.value().bytes_connectivity), 1.01 * bytes) << name;
  }
}

TEST(RoundTrip, EveryManifoldCorpusMesh) {
  std::ifstream manifest(QZ_CORPUS_DIR "/MANIFEST.tsv");
  ASSERT_TRUE(manifest) << "corpus not found at " QZ_CORPUS_DIR;
  std::string line;
  std::getline(manifest, line);
  int quads = 0, quads_ok = 0, polygons = 0, polygons_ok = 0, messy = 0, messy_ok = 0;
  auto failures = [] { return ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count(); };
  while (std::getline(manifest, line)) {
    std::vector<std::string> col;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) col.push_back(c);
    const bool pure_quad = col[5] == col[6];
    const bool manifold = col[13] == "0" && col[14].find("non_manifold_vertices") == std::string::npos &&
                          col[14].find("degenerate") == std::string::npos &&
                          col[14].find("inconsistently") == std::string::npos;
    const std::string path = QZ_CORPUS_DIR "/" + col[0];
    auto obj = io::read_obj(path);
    ASSERT_TRUE(obj.ok()) << obj.status().message;
    const Mesh& m = obj.value().mesh;
    if (!manifold) {
      // Messy: refused with the element named in strict mode; coded exactly by default (with a
      // repair section), lossless and quantized, adaptive and table residuals alike.
      EncodeOptions strict;
      strict.repair = false;
      auto enc = encode(m, strict);
      EXPECT_FALSE(enc.ok()) << col[0];
      if (!enc.ok()) EXPECT_GE(enc.status().face, 0) << col[0] << ": " << enc.status().message;
      const int before = failures();
      const StreamInfo v5 = expect_roundtrip(m, col[0]);
      const StreamInfo tables = expect_roundtrip(m, col[0], kFormatMajor, 0, ResidualCoding::kTables);
      const StreamInfo v7 = expect_roundtrip(m, col[0], kFormatMajor, 14);
      // (Manifold pieces plus edits, or the faces as they are, or welded, whichever is smaller.)
      EXPECT_TRUE(v5.repaired || v5.face_list || v5.split_copies) << col[0];
      EXPECT_TRUE(tables.repaired || tables.face_list || tables.split_copies) << col[0];
      EXPECT_TRUE(v7.repaired || v7.face_list || v7.split_copies) << col[0];
      if (v5.repaired && tables.repaired) EXPECT_EQ(tables.repair_merges, v5.repair_merges) << col[0];
      if (v5.repaired) EXPECT_GT(v5.repair_merges + v5.repair_flips + v5.repair_stored_faces, 0u) << col[0];
      std::printf("[corpus] %-40s V %6zu  F %6zu  messy: %llu vertex copies merged, %llu faces turned, %llu stored\n",
                  col[0].c_str(), m.vertex_count(), m.face_count(), (unsigned long long)v5.repair_merges,
                  (unsigned long long)v5.repair_flips, (unsigned long long)v5.repair_stored_faces);
      ++messy, messy_ok += failures() == before;
      continue;
    }
    const int before = failures();
    const StreamInfo v13 = expect_roundtrip(m, col[0]);
    const StreamInfo v10q = expect_roundtrip(m, col[0], kFormatMajor, 14);
    expect_roundtrip(m, col[0], kFormatMajor, 11);
    const StreamInfo tables = expect_roundtrip(m, col[0], kFormatMajor, 0, ResidualCoding::kTables);
    const StreamInfo tables_q = expect_roundtrip(m, col[0], kFormatMajor, 14, ResidualCoding::kTables);
    EXPECT_LE(v13.bytes_geometry, 12 * m.vertex_count() + 1) << col[0];
    EXPECT_FALSE(v13.repaired) << col[0];
    // The residual coding changes only the geometry: the same connectivity, and tables (faster
    // to decode) within their few hundred bytes plus a few percent of the adaptive models.
    // (Unless one of them is in parts and the other whole: that choice is by size, 3 %.)
    if (tables.parts == v13.parts) EXPECT_EQ(tables.bytes_connectivity, v13.bytes_connectivity) << col[0];
    EXPECT_LE(double(tables.bytes_geometry), 1.10 * double(v13.bytes_geometry) + 1600) << col[0];
    EXPECT_LE(double(tables_q.bytes_geometry), 1.10 * double(v10q.bytes_geometry) + 1600) << col[0];
    if (pure_quad) {
      const StreamInfo v1 = expect_roundtrip(m, col[0], kThesisFormat);
      EXPECT_EQ((long long)v1.handles, twice_genus(m)) << col[0];
      std::printf("[corpus] %-40s V %6zu  connectivity v1 %6zu B  v13 %5zu B  (%.3f bpv)\n",
                  col[0].c_str(), m.vertex_count(), v1.bytes_connectivity, v13.bytes_connectivity,
                  8.0 * double(v13.bytes_connectivity) / double(m.vertex_count()));
      ++quads, quads_ok += failures() == before;
    } else {
      EncodeOptions one;
      one.format = kThesisFormat;
      EXPECT_EQ(encode(m, one).status().code, Error::kNotQuad) << col[0];
      std::printf("[corpus] %-40s V %6zu  F %6zu  polygons %6llu  connectivity v13 %6zu B (%.3f bpv)\n",
                  col[0].c_str(), m.vertex_count(), m.face_count(), (unsigned long long)v13.polygons,
                  v13.bytes_connectivity, 8.0 * double(v13.bytes_connectivity) / double(m.vertex_count()));
      ++polygons, polygons_ok += failures() == before;
    }
  }
  std::printf("[corpus] round-tripped: pure-quad %d of %d, with other polygons %d of %d, messy %d of %d\n",
              quads_ok, quads, polygons_ok, polygons, messy_ok, messy);
  EXPECT_EQ(quads, 22);
  EXPECT_EQ(polygons, 16);
  EXPECT_EQ(messy, 10);
  EXPECT_EQ(messy_ok, messy);
}

// From 65,536 quads the coders predict from the predictor's corner lists only
// (geometry/topology.h); below, from all of them. Large meshes must come back exactly too:
// holes, triangles and shuffled ids, lossless and quantized; and a mirror-symmetric one, whose
// mirror pass rebuilds the encoder's lists complete and whose decoder builds them so at once.
TEST(RoundTrip, LargeMeshesPredictFromThePredictorsCornerLists) {
  std::mt19937 rng(76);
  const Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::torus_grid(262, 262), 0.02), 0.05));
  ASSERT_EQ(geom::corner_lists_for_size(m.face_indices.size()), geom::CornerLists::kPredictor);
  ASSERT_EQ(geom::corner_lists_for_size(4 * 9600), geom::CornerLists::kAll);
  EXPECT_FALSE(expect_roundtrip(m, "large torus", kFormatMajor, 0, ResidualCoding::kAdaptive).residual_tables);
  EXPECT_FALSE(expect_roundtrip(m, "large torus", kFormatMajor, 14, ResidualCoding::kAdaptive).residual_tables);
  // The default takes residual tables at this size (more than 65,536 vertices).
  EXPECT_TRUE(expect_roundtrip(m, "large torus").residual_tables);
  EXPECT_TRUE(expect_roundtrip(m, "large torus", kFormatMajor, 14).residual_tables);
  // A torus of 260 x 260 quads on a 3-decimal grid, symmetric about z = 0 (and x, y).
  Mesh sym = qt::torus_grid(260, 260);
  const double kTau = 6.283185307179586;
  for (uint32_t i = 0; i < 260; ++i)
    for (uint32_t j = 0; j < 260; ++j) {
      const double u = kTau * i / 260, v = kTau * j / 260, ring = 3 + std::cos(v);
      const double p[3] = {ring * std::cos(u), ring * std::sin(u), std::sin(v)};
      for (int k = 0; k < 3; ++k) sym.positions[3 * (size_t{i} * 260 + j) + k] = float(std::round(p[k] * 1000) / 1000);
    }
  const StreamInfo info = expect_roundtrip(sym, "large mirror-symmetric torus", kFormatMajor, 0, ResidualCoding::kAdaptive);
  EXPECT_NE(info.mirror_axis, 0u);
  const StreamInfo info8 = expect_roundtrip(sym, "large mirror-symmetric torus");
  EXPECT_NE(info8.mirror_axis, 0u);
  EXPECT_TRUE(info8.residual_tables);
}

// Extremes of degree and valence that real files have (a CAD disc: one polygon of 60,000
// corners; a fan of 20,000 triangles round one vertex; a file of one triangle 20,000 times):
// exact, and linear in the size (each was quadratic somewhere: 1-14 s at these sizes).
TEST(RoundTrip, HugePolygonsPolesAndRepeatsComeBackExactly) {
  const uint32_t n = 60000;
  Mesh disc;
  std::vector<uint32_t> corners(n);
  for (uint32_t i = 0; i < n; ++i) {
    const double a = 6.283185307179586 * i / n, r = 1 + 0.01 * (i % 7);
    disc.positions.insert(disc.positions.end(), {float(r * std::cos(a)), float(r * std::sin(a)), 0.f});
    corners[i] = i;
  }
  disc.add_face(corners);
  expect_roundtrip(disc, "60,000-gon");
  expect_roundtrip(disc, "60,000-gon, 14 bits", kFormatMajor, 14);

  Mesh fan;
  const uint32_t k = 20000;
  fan.positions = {0.01f, 0.02f, 1.f};
  for (uint32_t i = 0; i < k; ++i) {
    const double a = 6.283185307179586 * i / k, r = 1 + 0.3 * ((i * 7919) % 101) / 101.0;
    fan.positions.insert(fan.positions.end(), {float(r * std::cos(a)), float(r * std::sin(a)), float((i * 31) % 17) / 170.f});
  }
  for (uint32_t i = 0; i < k; ++i) fan.add_face(std::vector<uint32_t>{0, 1 + (i * 7) % k, 1 + (i * 7 + 1) % k});
  expect_roundtrip(fan, "20,000-triangle fan");
  expect_roundtrip(fan, "20,000-triangle fan, 14 bits", kFormatMajor, 14);

  Mesh same;
  same.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (int i = 0; i < 20000; ++i) same.add_face(std::vector<uint32_t>{0, 1, 2});
  auto e = encode(same);
  ASSERT_TRUE(e.ok()) << e.status().message;
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok()) << d.status().message;
  EXPECT_EQ(d.value().face_indices, same.face_indices);
  EXPECT_EQ(d.value().positions, same.positions);
}

// Non-finite positions: lossless keeps them bit for bit; quantizing refuses them, naming the
// vertex (an infinite one made every other vertex decode at the grid's corner, a NaN as 0).
TEST(RoundTrip, NonFinitePositionsAreKeptLosslessOrRefusedQuantized) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    Mesh m = qt::torus_grid(6, 5);
    m.positions[3 * 7 + 1] = bad;
    auto lossless = encode(m);
    ASSERT_TRUE(lossless.ok()) << lossless.status().message;
    auto back = decode(lossless.value());
    ASSERT_TRUE(back.ok());
    EncodeReport rep;
    (void)encode(m, {}, &rep);
    EXPECT_FALSE(io::compare_roundtrip(m, back.value(), rep, 0).has_value());
    EncodeOptions q;
    q.quantization_bits = 14;
    auto refused = encode(m, q);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.status().code, Error::kInvalidArgument);
    EXPECT_NE(refused.status().message.find("vertex 8 "), std::string::npos) << refused.status().message;
  }
}
