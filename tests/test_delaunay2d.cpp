// The 2D Delaunay coder (format 4): exact predicates, the tie-break, the decoder's CDT, and
// round trips of the kinds of design/delaunay2d.md (random Delaunay, random flips, exact and
// jittered grids, holes, non-convex outlines, terrains, co-circular sets), refusals, and
// corrupted streams.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "quadzip/io.h"
#include "planar/cdt.h"
#include "planar/predicates.h"
#include "stream/container.h"
#include "core/byte_io.h"
#include "planar_meshes.h"
#include "quadzip/quadzip.h"

namespace quadzip {
namespace {

using planar::Point;
using planar::TriTable;
using namespace gen2d;

// Structural validity of a triangle table over points p: CCW triangles, symmetric opposites
// across the same edge, a corner per vertex.
std::string check_table(const TriTable& t, const std::vector<Point>& p) {
  for (uint32_t tri = 0; tri < t.triangle_count(); ++tri)
    if (planar::orient(p[t.v[3 * tri]], p[t.v[3 * tri + 1]], p[t.v[3 * tri + 2]]) <= 0)
      return "triangle " + std::to_string(tri) + " not counter-clockwise";
  for (uint32_t c = 0; c < t.v.size(); ++c) {
    const uint32_t d = t.o[c];
    if (d == planar::kNoCorner) continue;
    if (t.o[d] != c) return "opposite not symmetric at corner " + std::to_string(c);
    if (t.v[planar::next_corner(c)] != t.v[planar::prev_corner(d)] ||
        t.v[planar::prev_corner(c)] != t.v[planar::next_corner(d)])
      return "opposite corners across different edges at " + std::to_string(c);
  }
  for (uint32_t v = 0; v < t.corner_of.size(); ++v)
    if (t.corner_of[v] == planar::kNoCorner || t.v[t.corner_of[v]] != v) return "bad corner_of " + std::to_string(v);
  return {};
}

std::string check_delaunay(const TriTable& t, const std::vector<Point>& p) {
  for (uint32_t c = 0; c < t.v.size(); ++c) {
    const uint32_t d = t.o[c];
    if (d == planar::kNoCorner) continue;
    if (planar::illegal(p[t.v[planar::next_corner(c)]], p[t.v[planar::prev_corner(c)]], p[t.v[c]], p[t.v[d]]))
      return "illegal edge at corner " + std::to_string(c);
  }
  return {};
}

// Points on a k x k lattice, row by row, with the outer square as the one border loop.
std::vector<Point> lattice(int k, int64_t step, std::vector<uint32_t>& loop_order) {
  std::vector<Point> pts;
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) pts.push_back({x * step, y * step});
  loop_order.clear();
  for (int x = 0; x < k - 1; ++x) loop_order.push_back(uint32_t(x));
  for (int y = 0; y < k - 1; ++y) loop_order.push_back(uint32_t(y * k + k - 1));
  for (int x = k - 1; x > 0; --x) loop_order.push_back(uint32_t((k - 1) * k + x));
  for (int y = k - 1; y > 0; --y) loop_order.push_back(uint32_t(y * k));
  return pts;
}

// Reorders points so that the loop comes first (the stream layout).
std::vector<Point> loop_first(const std::vector<Point>& pts, const std::vector<uint32_t>& loop) {
  std::vector<Point> out;
  std::vector<uint8_t> used(pts.size(), 0);
  for (uint32_t v : loop) out.push_back(pts[v]), used[v] = 1;
  for (uint32_t v = 0; v < pts.size(); ++v)
    if (!used[v]) out.push_back(pts[v]);
  return out;
}

TEST(Delaunay2D, PredicatesAreExactAtTheGridLimit) {
  const int64_t big = (int64_t{1} << planar::kCoordBits) - 1;
  // Four co-circular corners of the largest square: incircle is exactly zero.
  EXPECT_EQ(planar::sign_incircle({0, 0}, {big, 0}, {big, big}, {0, big}), 0);
  EXPECT_EQ(planar::sign_incircle({0, 0}, {big, 0}, {big, big}, {1, big - 1}), 1);
  EXPECT_EQ(planar::sign_incircle({0, 0}, {big, 0}, {big, big}, {-1, big}), -1);
  EXPECT_GT(planar::orient({0, 0}, {big, 0}, {big, big}), 0);
}

TEST(Delaunay2D, UnitSquareDiagonalOfTheTieBreak) {
  // design/delaunay2d.md section 2: the loop (0,0),(1,0),(1,1),(0,1) -> diagonal (1,0)-(0,1),
  // because (1,1) is the lexicographic maximum and must not be an endpoint of the diagonal
  // opposite... i.e. the flip rule peels (1,1) off as an ear.
  const std::vector<Point> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const uint32_t loops[] = {4};
  auto cdt = planar::build_cdt(pts, loops, planar::cdt_work_limit(4));
  ASSERT_TRUE(cdt.ok()) << cdt.status().message;
  const TriTable& t = cdt.value();
  ASSERT_EQ(t.triangle_count(), 2u);
  EXPECT_NE(t.edge_corner(1, 3), planar::kNoCorner);
  EXPECT_EQ(t.edge_corner(0, 2), planar::kNoCorner);
}

TEST(Delaunay2D, LatticeCdtIsValidAndCanonical) {
  for (int k : {2, 3, 5, 8, 17, 40}) {
    std::vector<uint32_t> loop;
    const auto pts = loop_first(lattice(k, 3, loop), loop);
    const uint32_t loops[] = {uint32_t(loop.size())};
    auto cdt = planar::build_cdt(pts, loops, planar::cdt_work_limit(pts.size()));
    ASSERT_TRUE(cdt.ok()) << "k=" << k << ": " << cdt.status().message;
    EXPECT_EQ(check_table(cdt.value(), pts), "") << k;
    EXPECT_EQ(check_delaunay(cdt.value(), pts), "") << k;
    EXPECT_EQ(cdt.value().triangle_count(), uint32_t(2 * (k - 1) * (k - 1))) << k;
  }
}


EncodeOptions delaunay_options(uint32_t bits = 0) {
  EncodeOptions o;
  o.method = Method::kDelaunay2D;
  o.allow_fallback = false;
  o.quantization_bits = bits;
  return o;
}

struct Trip {
  bool ok = false;
  EncodeReport report;
  size_t bytes = 0;
};

// Encode, decode, compare exactly (or within the quantization bound).
Trip round_trip(const Mesh& mesh, uint32_t bits = 0) {
  Trip t;
  auto enc = encode(mesh, delaunay_options(bits), &t.report);
  EXPECT_TRUE(enc.ok()) << enc.status().message;
  if (!enc.ok()) return t;
  EXPECT_EQ(t.report.format, 4u);
  auto dec = decode(enc.value());
  EXPECT_TRUE(dec.ok()) << dec.status().message;
  if (!dec.ok()) return t;
  float extent = 0;
  for (float x : mesh.positions) extent = std::max(extent, std::fabs(x));
  const double tol = bits ? t.report.max_error + 2 * double(extent) * 0x1p-24 : 0;
  auto diff = io::compare_roundtrip(mesh, dec.value(), t.report, tol);
  EXPECT_FALSE(diff.has_value()) << *diff;
  auto info = inspect(enc.value());
  EXPECT_TRUE(info.ok());
  if (info.ok()) {
    EXPECT_EQ(info.value().flips, t.report.flips);
    EXPECT_EQ(info.value().bytes_connectivity, t.report.bytes_connectivity);
  }
  t.ok = !diff.has_value();
  t.bytes = enc.value().size();
  return t;
}

TEST(Delaunay2D, CdtOfRandomPointsIsAValidDelaunayTriangulation) {
  std::mt19937 rng(13);
  for (int i = 0; i < 30; ++i) {
    const int64_t range = int64_t{1} << (4 + i % 24);
    const size_t n = std::min<size_t>(3 + rng() % 2000, size_t(range * range / 2));
    const Planar m = delaunay(random_points(rng, n, range));
    ASSERT_FALSE(m.tris.empty()) << i;
    TriTable t;
    t.v = m.tris;
    // Euler: a triangulation of n points with h on the hull has 2n - h - 2 triangles.
    EXPECT_EQ(m.tris.size() / 3, 2 * n - hull(m.pts).size() - 2) << i;
    auto cdt = planar::build_cdt(m.pts, std::vector<uint32_t>{uint32_t(hull(m.pts).size())}, planar::cdt_work_limit(n));
    ASSERT_TRUE(cdt.ok());
    EXPECT_EQ(check_table(cdt.value(), m.pts), "") << i;
    EXPECT_EQ(check_delaunay(cdt.value(), m.pts), "") << i;
  }
}

TEST(Delaunay2D, RandomDelaunayMeshesNeedNoFlips) {
  std::mt19937 rng(1);
  for (int i = 0; i < 40; ++i) {
    const Planar m = delaunay(random_points(rng, 20 + rng() % 600, 1 << (8 + i % 12)));
    const Trip t = round_trip(to_mesh(rng, m, i % 3 == 0, Coords::kIntegers, i % 4));
    EXPECT_TRUE(t.ok);
    EXPECT_EQ(t.report.flips, 0u);
    EXPECT_LE(t.report.bytes_connectivity, 12u);  // flags, counts, loop size, F = 0
  }
  // The <= 0.05 bits per vertex target, from 1,000 vertices (6 bytes: n, flags, L, one loop
  // size, F = 0).
  for (size_t n : {1000, 2000}) {
    const Planar big = delaunay(random_points(rng, n, 1 << 20));
    const Trip t = round_trip(to_mesh(rng, big, false, Coords::kIntegers));
    EXPECT_LE(8.0 * double(t.report.bytes_connectivity) / double(n), 0.05) << n;
  }
}

TEST(Delaunay2D, RandomFlipsRoundTrip) {
  std::mt19937 rng(2);
  for (int i = 0; i < 60; ++i) {
    Planar m = delaunay(random_points(rng, 30 + rng() % 800, 1 << (10 + i % 10)));
    const size_t edges = m.tris.size() / 2;
    random_flips(rng, m, edges * (i % 2 ? 5 : 30) / 100);
    const Trip t = round_trip(to_mesh(rng, m, i % 4 == 1, i % 3 == 0 ? Coords::kBinary : Coords::kIntegers));
    EXPECT_TRUE(t.ok) << i;
    EXPECT_GT(t.report.flips, 0u) << i;
  }
}

TEST(Delaunay2D, GridsHolesIslandsAndNonConvexOutlines) {
  std::mt19937 rng(3);
  int cases = 0;
  for (int i = 0; i < 48; ++i) {
    const int k = 4 + int(rng() % 30);
    const int h = std::max(1, k / 4);
    Planar m;
    switch (i % 6) {
      case 0: m = grid(rng, k, 100, 24, true, kAll); break;               // jittered, random diagonals
      case 1: m = grid(rng, k, 100, 0, true, kAll); break;                // exact, random diagonals
      case 2: m = grid(rng, k, 100, 0, false, kAll); break;               // exact, one direction
      case 3:  // L-shaped outline and two holes
        m = grid(rng, std::max(k, 12), 100, 20, true, [&](int x, int y) {
          const int kk = std::max(k, 12), hh = kk / 4;
          return !(x >= kk - hh && y >= kk - hh) && !(hh <= x && x < hh + 2 && hh <= y && y < hh + 2) &&
                 !(2 * hh <= x && x < 2 * hh + 3 && hh <= y && y < hh + 3);
        });
        break;
      case 4:  // a hole with an island inside (a ring of removed cells)
        m = grid(rng, std::max(k, 9), 100, 20, true, [&](int x, int y) {
          const int kk = std::max(k, 9);
          const bool ring = (x >= 2 && x <= kk - 3 && y >= 2 && y <= kk - 3) &&
                            !(x >= 3 && x <= kk - 4 && y >= 3 && y <= kk - 4);
          return !ring;
        });
        break;
      case 5:  // two separate components (comb-like non-convex outlines)
        m = grid(rng, k + 4, 100, 20, true, [&](int x, int y) { return x != (k + 4) / 2 && !(y > h && x % 3 == 1 && y < k); });
        break;
    }
    if (m.tris.empty()) continue;
    const Trip t = round_trip(to_mesh(rng, m, i % 5 == 0, i % 2 ? Coords::kDecimals3 : Coords::kIntegers, i % 3));
    EXPECT_TRUE(t.ok) << "case " << i;
    ++cases;
  }
  EXPECT_EQ(cases, 48);
}

TEST(Delaunay2D, ExactGridInOneDirectionCostsAlmostNothing) {
  std::mt19937 rng(4);
  const Planar m = grid(rng, 60, 7, 0, false, kAll);  // every cell co-circular, every diagonal "wrong"
  const Trip t = round_trip(to_mesh(rng, m, false, Coords::kIntegers));
  EXPECT_GT(t.report.flips, 3000u);
  EXPECT_LE(8.0 * double(t.report.bytes_connectivity) / double(m.pts.size()), 0.05);
}

TEST(Delaunay2D, CoCircularPointSets) {
  // The 36 lattice points on the circle of radius 65 (65^2 = 5^2 * 13^2), with and without
  // the centre, and concentric circles: Delaunay plus random flips, random numbering.
  std::vector<Point> circle;
  for (int64_t x = -65; x <= 65; ++x)
    for (int64_t y = -65; y <= 65; ++y)
      if (x * x + y * y == 65 * 65) circle.push_back({x + 200, y + 200});
  ASSERT_EQ(circle.size(), 36u);
  std::mt19937 rng(5);
  for (int i = 0; i < 30; ++i) {
    std::vector<Point> pts = circle;
    if (i % 2) pts.push_back({200, 200});
    if (i % 3 == 2)
      for (const Point& q : circle) pts.push_back({200 + (q.x - 200) * 2, 200 + (q.y - 200) * 2});
    Planar m = delaunay(pts);
    random_flips(rng, m, rng() % 40);
    EXPECT_TRUE(round_trip(to_mesh(rng, m, i % 4 == 0, Coords::kIntegers)).ok) << i;
  }
}

TEST(Delaunay2D, TerrainCarriesZ) {
  std::mt19937 rng(6);
  for (int i = 0; i < 10; ++i) {
    Planar m = delaunay(random_points(rng, 300 + rng() % 500, 1 << 16));
    random_flips(rng, m, m.tris.size() / 16);
    std::vector<float> z;
    for (const Point& q : m.pts) z.push_back(float(std::sin(double(q.x) / 3000) * 40 + double(rng() % 1000) / 977.0));
    z.push_back(-1.0f);  // loose vertices get z values too
    const Trip t = round_trip(to_mesh(rng, m, false, Coords::kIntegers, 2, &z));
    EXPECT_TRUE(t.ok);
  }
}

TEST(Delaunay2D, QuantizedFloatsWithinHalfAStep) {
  std::mt19937 rng(7);
  for (uint32_t bits : {10u, 14u, 20u, 28u}) {
    // Irregular float positions: Delaunay of integer points, then moved by a fraction of a
    // unit that the grid cannot hold exactly.
    Planar m = delaunay(random_points(rng, 500, 1 << 12));
    random_flips(rng, m, 50);
    Mesh mesh = to_mesh(rng, m, false, Coords::kIntegers);
    for (size_t i = 0; i < mesh.positions.size(); i += 3) mesh.positions[i] = mesh.positions[i] * 1.0001f + 0.37f;
    auto enc = encode(mesh, delaunay_options(bits));
    if (!enc.ok()) {
      // Quantization may merge or fold vertices on a coarse grid; the refusal must say so.
      EXPECT_EQ(enc.status().code, Error::kNotPlanar) << enc.status().message;
      EXPECT_LE(bits, 10u) << enc.status().message;
      continue;
    }
    EXPECT_TRUE(round_trip(mesh, bits).ok) << bits;
  }
}

TEST(Delaunay2D, LosslessFallsBackOffGridAndRefusesWhenAskedNotTo) {
  std::mt19937 rng(8);
  Planar m = delaunay(random_points(rng, 200, 1 << 12));
  Mesh mesh = to_mesh(rng, m, false, Coords::kIntegers);
  for (size_t i = 0; i < mesh.positions.size(); i += 3) mesh.positions[i] = std::nextafter(mesh.positions[i] / 3.0f, 9.0f) + 1e-3f;
  EncodeOptions strict = delaunay_options();
  auto refused = encode(mesh, strict);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code, Error::kTooLarge);
  EXPECT_NE(refused.status().message.find("-q BITS"), std::string::npos);
  EncodeOptions lenient = strict;
  lenient.allow_fallback = true;
  EncodeReport rep;
  auto enc = encode(mesh, lenient, &rep);
  ASSERT_TRUE(enc.ok());
  EXPECT_EQ(rep.format, kFormatMajor);
  EXPECT_FALSE(rep.fallback_reason.empty());
  auto dec = decode(enc.value());
  ASSERT_TRUE(dec.ok());
  EXPECT_FALSE(io::compare_roundtrip(mesh, dec.value(), rep).has_value());
}

// The double chain (design/delaunay2d.md section 4): two convex chains of k points triangulated
// by two fans need exactly k(k-1)/2 flips in k-1 rounds; beyond the cap 16 m + 1024 the encoder
// falls back to the polygon coder (or refuses when told not to).
Planar double_chain(int k, int64_t w, int64_t h) {
  Planar m;
  const double mid = (k - 1) / 2.0;
  for (int i = 0; i < k; ++i) m.pts.push_back({2 * i * w, -int64_t((i - mid) * (i - mid))});
  for (int i = 0; i < k; ++i) m.pts.push_back({(2 * i + 1) * w, h + int64_t((i - mid) * (i - mid))});
  for (int j = 0; j + 1 < k; ++j) m.tris.insert(m.tris.end(), {0u, uint32_t(k + j + 1), uint32_t(k + j)});
  for (int i = 0; i + 1 < k; ++i) m.tris.insert(m.tris.end(), {uint32_t(i), uint32_t(i + 1), uint32_t(2 * k - 1)});
  return m;
}

TEST(Delaunay2D, QuadraticFlipsAreCappedWithFallback) {
  std::mt19937 rng(14);
  for (int k : {5, 12, 20, 40}) {
    const Trip t = round_trip(to_mesh(rng, double_chain(k, 1000, 3000), false, Coords::kIntegers));
    EXPECT_TRUE(t.ok) << k;
    EXPECT_EQ(t.report.flips, uint64_t(k) * (k - 1) / 2) << k;
    EXPECT_EQ(t.report.rounds, uint32_t(k - 1)) << k;
  }
  const Mesh big = to_mesh(rng, double_chain(120, 1000, 30000), false, Coords::kIntegers);
  auto refused = encode(big, delaunay_options());
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code, Error::kTooLarge);
  EXPECT_NE(refused.status().message.find("cap"), std::string::npos) << refused.status().message;
  EncodeOptions lenient = delaunay_options();
  lenient.allow_fallback = true;
  EncodeReport rep;
  auto enc = encode(big, lenient, &rep);
  ASSERT_TRUE(enc.ok());
  EXPECT_EQ(rep.format, kFormatMajor);
  auto dec = decode(enc.value());
  ASSERT_TRUE(dec.ok());
  EXPECT_FALSE(io::compare_roundtrip(big, dec.value(), rep).has_value());
}

// ---- refusals -------------------------------------------------------------------------------

Status refusal(const Mesh& m) {
  auto e = encode(m, delaunay_options());
  EXPECT_FALSE(e.ok());
  return e.ok() ? Status{} : e.status();
}

Mesh soup(std::vector<float> xy, std::vector<std::vector<uint32_t>> faces) {
  Mesh m;
  for (size_t i = 0; i < xy.size(); i += 2) m.positions.insert(m.positions.end(), {xy[i], xy[i + 1], 0.0f});
  for (auto& f : faces) m.add_face(f);
  return m;
}

TEST(Delaunay2D, RefusalsNameTheProblem) {
  const std::vector<float> square = {0, 0, 1, 0, 1, 1, 0, 1};
  auto expect = [](const Mesh& m, Error code, const char* words) {
    const Status s = refusal(m);
    EXPECT_EQ(s.code, code) << s.message;
    EXPECT_NE(s.message.find(words), std::string::npos) << s.message;
  };
  expect(soup(square, {{0, 1, 2, 3}}), Error::kNotPlanar, "triangle meshes only");
  expect(soup({0, 0, 1, 0, 2, 0}, {{0, 1, 2}}), Error::kNotPlanar, "zero area");
  expect(soup({0, 0, 1, 0, 1, 1, 1, 1, 0, 1}, {{0, 1, 2}, {0, 3, 4}}), Error::kNotPlanar, "duplicate (x,y)");
  // A fold: vertex 2 of the square (0,0) (2,0) (2,2) (0,2) dragged to (-1,3) turns the second
  // triangle over.
  expect(soup({0, 0, 2, 0, -1, 3, 0, 2}, {{0, 1, 2}, {0, 2, 3}}), Error::kNotPlanar, "face 2 is clockwise");
  // Bowtie: two triangles sharing one vertex.
  expect(soup({0, 0, 1, 0, 0, 1, -1, 0, 0, -1}, {{0, 1, 2}, {0, 3, 4}}), Error::kNonManifoldVertex, "border twice");
  // Three triangles on one edge.
  expect(soup({0, 0, 1, 0, 0.5f, 1, 0.5f, 2, 0.5f, -1}, {{0, 1, 2}, {0, 1, 3}, {1, 0, 4}}), Error::kNonManifoldEdge,
         "twice in the same direction");
  // Two overlapping squares (each valid alone): only the CDT check can see it.
  expect(soup({0, 0, 2, 0, 2, 2, 0, 2, 1, 1, 3, 1, 3, 3, 1, 3}, {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}}),
         Error::kNotPlanar, "not a planar triangulation");
  // A vertex inside a foreign face.
  expect(soup({0, 0, 4, 0, 0, 4, 1, 1, 2, 1, 1, 2}, {{0, 1, 2}, {3, 4, 5}}), Error::kNotPlanar, "not a planar triangulation");
  // A closed surface has no border.
  Mesh tet = soup({0, 0, 4, 0, 0, 4, 1, 1}, {{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}});
  EXPECT_EQ(refusal(tet).code, Error::kNotPlanar);
}

TEST(Delaunay2D, PointCloudsAndEmptyMeshes) {
  Mesh empty;
  auto e = encode(empty, delaunay_options());
  ASSERT_TRUE(e.ok()) << e.status().message;
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value().vertex_count(), 0u);
  std::mt19937 rng(9);
  Planar cloud;
  cloud.pts = random_points(rng, 50, 100);
  EXPECT_TRUE(round_trip(to_mesh(rng, cloud, false, Coords::kIntegers)).ok);
}

// ---- hostile streams ------------------------------------------------------------------------

std::vector<Mesh> hostile_samples() {
  std::mt19937 rng(10);
  Planar a = delaunay(random_points(rng, 120, 1 << 10));
  random_flips(rng, a, 40);
  Planar b = grid(rng, 8, 100, 20, true, [](int x, int y) { return !(x >= 3 && x < 5 && y >= 3 && y < 5); });
  return {to_mesh(rng, a, false, Coords::kIntegers, 2), to_mesh(rng, b, true, Coords::kDecimals3)};
}

TEST(Delaunay2D, EveryTruncationIsRejected) {
  for (const Mesh& m : hostile_samples()) {
    auto e = encode(m, delaunay_options());
    ASSERT_TRUE(e.ok());
    for (size_t n = 0; n < e.value().size(); ++n) {
      std::vector<uint8_t> cut(e.value().begin(), e.value().begin() + n);
      EXPECT_FALSE(decode(cut).ok()) << n;
    }
  }
}

TEST(Delaunay2D, RandomByteChangesAreCaughtByTheChecksum) {
  // A changed flip bit often decodes to another valid triangulation (design note section 8);
  // the container's CRC is what rejects it.
  std::mt19937 rng(15);
  for (const Mesh& m : hostile_samples()) {
    auto e = encode(m, delaunay_options());
    ASSERT_TRUE(e.ok());
    for (int i = 0; i < 300; ++i) {
      std::vector<uint8_t> t = e.value();
      t[20 + rng() % (t.size() - 20)] ^= uint8_t(1u << (rng() % 8));
      auto d = decode(t);
      ASSERT_FALSE(d.ok());
      EXPECT_EQ(d.status().code, Error::kChecksumMismatch);
    }
  }
}

TEST(Delaunay2D, ForgedSectionsWithValidChecksumNeverCrash) {
  // Mutated sections re-wrapped with a correct CRC: the decoder's own checks must hold, and
  // whatever decodes is a valid planar triangulation (it re-encodes).
  std::mt19937 rng(11);
  int rejected = 0, valid = 0;
  for (const Mesh& m : hostile_samples()) {
    auto e = encode(m, delaunay_options());
    ASSERT_TRUE(e.ok());
    auto c = read_container(e.value());
    ASSERT_TRUE(c.ok());
    const std::vector<uint8_t> section(c.value().sections[0].bytes.begin(), c.value().sections[0].bytes.end());
    for (int i = 0; i < 700; ++i) {
      std::vector<uint8_t> t = section;
      const size_t at = rng() % t.size();
      switch (i % 4) {
        case 0: t[at] = uint8_t(rng()); break;
        case 1: t[at] ^= uint8_t(1u << (rng() % 8)); break;
        case 2: std::swap(t[at], t[rng() % t.size()]); break;
        case 3: t.resize(at); break;
      }
      const Section s[] = {{uint8_t(SectionId::kDelaunay2D), t}};
      auto d = decode(write_container(s, 4));
      if (!d.ok()) {
        ++rejected;
        EXPECT_FALSE(d.status().message.empty());
        continue;
      }
      ++valid;
      EXPECT_TRUE(encode(d.value(), delaunay_options()).ok());
    }
  }
  std::printf("[forged delaunay2d] %d rejected, %d decoded to valid triangulations\n", rejected, valid);
  EXPECT_GT(rejected, 0);
}

TEST(Delaunay2D, ForgedFlipCountsAreCapped) {
  // A Delaunay mesh's section ends with the flip count 0 and nothing after it; forge counts
  // beyond the format's cap (16 m + 1024) and a count within it without the flips.
  std::mt19937 rng(12);
  const Mesh m = to_mesh(rng, delaunay(random_points(rng, 200, 1 << 12)), false, Coords::kIntegers);
  auto e = encode(m, delaunay_options());
  ASSERT_TRUE(e.ok());
  auto c = read_container(e.value());
  ASSERT_TRUE(c.ok());
  const auto sec = c.value().sections[0].bytes;
  ASSERT_EQ(sec.back(), 0);
  for (uint64_t forged : {uint64_t{5}, uint64_t{16 * 200 + 1025}, uint64_t{1} << 40, ~uint64_t{0} >> 1}) {
    core::ByteWriter w;
    w.bytes(sec.first(sec.size() - 1));
    w.varint(forged);
    for (int i = 0; i < 16; ++i) w.u8(uint8_t(rng()));
    const Section s[] = {{uint8_t(SectionId::kDelaunay2D), w.buffer()}};
    auto d = decode(write_container(s, 4));
    if (d.ok()) {
      EXPECT_EQ(forged, 5u);  // a few random flips can be valid; the result must still be planar
      EXPECT_TRUE(encode(d.value(), delaunay_options()).ok());
    } else {
      EXPECT_FALSE(d.status().message.empty());
    }
  }
}

}  // namespace
}  // namespace quadzip
