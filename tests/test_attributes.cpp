// Corner attributes (texture coordinates and normals, docs/FORMAT.md section 8): seams,
// corners without a value, unused and shared table entries, every format and method, OBJ
// syntax, bad indices, and hostile attribute sections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "attributes/corner_attributes.h"
#include "core/float_grid.h"
#include "stream/container.h"
#include "forge.h"
#include "quadzip/io.h"
#include "planar_meshes.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// Gives every corner a texture coordinate (and optionally a normal): per vertex one or more
// values (seams with probability `seams`), some corners without any (`holes`), a few values
// shared by unrelated vertices, and unused table entries.
void add_attributes(std::mt19937& rng, Mesh& m, double seams, double holes, bool normals) {
  std::uniform_real_distribution<float> u(-2, 2);
  std::vector<std::vector<uint32_t>> per_vertex(m.vertex_count());
  m.texcoords.clear(), m.texcoord_indices.clear(), m.normals.clear(), m.normal_indices.clear();
  for (size_t c = 0; c < m.face_indices.size(); ++c) {
    auto& mine = per_vertex[m.face_indices[c]];
    uint32_t e;
    if (std::bernoulli_distribution(holes)(rng)) {
      e = kNoAttribute;
    } else if (!mine.empty() && !std::bernoulli_distribution(seams)(rng)) {
      e = mine[rng() % mine.size()];
    } else if (!m.texcoords.empty() && rng() % 10 == 0) {
      e = uint32_t(rng() % (m.texcoords.size() / 2));  // shared with another vertex
      mine.push_back(e);
    } else {
      e = uint32_t(m.texcoords.size() / 2);
      m.texcoords.insert(m.texcoords.end(), {u(rng), u(rng)});
      mine.push_back(e);
    }
    m.texcoord_indices.push_back(e);
  }
  for (int i = 0; i < 3; ++i) m.texcoords.insert(m.texcoords.end(), {u(rng), u(rng)});  // unused
  if (!normals) return;
  for (size_t c = 0; c < m.face_indices.size(); ++c) {
    m.normal_indices.push_back(uint32_t(m.normals.size() / 3));
    m.normals.insert(m.normals.end(), {u(rng), u(rng), u(rng)});
  }
}

void expect_round_trip(const Mesh& m, const EncodeOptions& opt) {
  EncodeReport rep;
  auto e = encode(m, opt, &rep);
  ASSERT_TRUE(e.ok()) << e.status().message;
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok()) << d.status().message;
  auto diff = io::compare_roundtrip(m, d.value(), rep);
  EXPECT_FALSE(diff.has_value()) << *diff;
  EXPECT_EQ(rep.texcoord_order.size(), m.texcoords.size() / 2);
  EXPECT_GT(rep.bytes_attributes, 0u);
  auto info = inspect(e.value());
  ASSERT_TRUE(info.ok());
  EXPECT_GE(info.value().format_minor, 1u);  // 2 when the geometric predictors paid
  EXPECT_LE(info.value().format_minor, 2u);
  EXPECT_EQ(info.value().texcoords, m.texcoords.size() / 2);
}

// A lossless table comes back with the same values bit for bit (-0 apart from 0), in the
// decoder's order of first use.
void expect_same_values(std::vector<float> a, std::vector<float> b) {
  std::vector<uint32_t> x, y;
  for (float f : a) x.push_back(core::float_bits(f));
  for (float f : b) y.push_back(core::float_bits(f));
  std::sort(x.begin(), x.end()), std::sort(y.begin(), y.end());
  EXPECT_EQ(x, y);
}

}  // namespace

TEST(Attributes, SeamsHolesSharedAndUnusedEntriesRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 60; ++i) {
    Mesh m = i % 3 == 0 ? qt::torus_grid(3 + i % 5, 4 + i % 3)
                        : qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::cube_grid(2 + i % 3), 0.1), 0.3));
    add_attributes(rng, m, i % 4 * 0.1, i % 5 == 0 ? 0.2 : 0.0, i % 2 == 0);
    for (uint32_t format : {kFormatMajor, kThesisFormat}) {
      if (format == kThesisFormat && i % 3 != 0) continue;  // the thesis's stream: quads only
      EncodeOptions opt;
      opt.format = format;
      expect_round_trip(m, opt);
    }
  }
}

TEST(Attributes, QuantizedPositionsKeepAttributesExact) {
  std::mt19937 rng(2);
  Mesh m = qt::torus_grid(9, 7);
  add_attributes(rng, m, 0.3, 0.0, true);
  EncodeOptions opt;
  opt.quantization_bits = 12;
  EncodeReport rep;
  auto e = encode(m, opt, &rep);
  ASSERT_TRUE(e.ok());
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(io::compare_roundtrip(m, d.value(), rep, rep.max_error + 1e-5).has_value());
}

TEST(Attributes, Delaunay2DCarriesThemToo) {
  std::mt19937 rng(3);
  gen2d::Planar p = gen2d::grid(rng, 9, 100, 20, true, gen2d::kAll);
  Mesh m = gen2d::to_mesh(rng, p, false, gen2d::Coords::kIntegers);
  add_attributes(rng, m, 0.2, 0.1, true);
  EncodeOptions opt;
  opt.method = Method::kDelaunay2D;
  opt.allow_fallback = false;
  expect_round_trip(m, opt);
}

// Quantized delaunay2d positions: the encoder predicts the attributes from the positions the
// decoder will have (computed from the coded grid values, not by decoding its own section),
// flat and 2.5D; any difference would make the decoded attributes wrong.
TEST(Attributes, Delaunay2DQuantizedPredictsFromDecodedPositions) {
  std::mt19937 rng(5);
  gen2d::Planar p = gen2d::grid(rng, 12, 100, 30, true, gen2d::kAll);
  std::vector<float> heights(97);
  for (float& h : heights) h = float(int(rng() % 2000)) / 7.0f;
  const std::vector<float>* const flat = nullptr;
  for (const std::vector<float>* z : {flat, static_cast<const std::vector<float>*>(&heights)}) {
    Mesh m = gen2d::to_mesh(rng, p, false, gen2d::Coords::kIntegers, 0, z);
    add_attributes(rng, m, 0.2, 0.0, true);
    for (uint32_t bits : {0u, 9u, 16u}) {
      EncodeOptions opt;
      opt.method = Method::kDelaunay2D;
      opt.allow_fallback = false;
      opt.quantization_bits = bits;
      EncodeReport rep;
      auto e = encode(m, opt, &rep);
      ASSERT_TRUE(e.ok()) << e.status().message;
      ASSERT_EQ(rep.format, kDelaunay2DFormat);
      auto d = decode(e.value());
      ASSERT_TRUE(d.ok()) << d.status().message;
      std::vector<float> want(rep.texcoord_order.size() * 2);  // the table in order of first use, exact
      for (size_t i = 0; i < rep.texcoord_order.size(); ++i)
        want[2 * i] = m.texcoords[2 * rep.texcoord_order[i]], want[2 * i + 1] = m.texcoords[2 * rep.texcoord_order[i] + 1];
      EXPECT_EQ(d.value().texcoords, want) << (z ? "2.5D, " : "flat, ") << bits << " bits";
      const double tol = bits ? rep.max_error * 1.0001 + 1e-6 : 0;
      EXPECT_FALSE(io::compare_roundtrip(m, d.value(), rep, tol).has_value()) << bits;
    }
  }
}

// Flat shading: a normal per face, every corner of the face using it (as ico spheres and CAD
// exports come). Each corner after a face's first is one bit (the face guess), not an index
// into the table: the attributes cost under 2 bytes per face at 10 bits, where an index each
// cost over 3; and they come back exactly.
TEST(Attributes, ANormalPerFaceCostsABitPerCorner) {
  Mesh m = qt::torus_grid(24, 16);  // vertex i * 16 + j, placed on a real torus
  for (uint32_t i = 0; i < 24; ++i)
    for (uint32_t j = 0; j < 16; ++j) {
      const double u = 6.283185307179586 * i / 24, v = 6.283185307179586 * j / 16, ring = 3 + std::cos(v);
      const float p[3] = {float(ring * std::cos(u)), float(ring * std::sin(u)), float(std::sin(v))};
      for (int k = 0; k < 3; ++k) m.positions[3 * (size_t{i} * 16 + j) + k] = p[k];
    }
  for (size_t f = 0; f < m.face_count(); ++f) {
    const auto c = m.face(f);
    auto p = [&](int i, int k) { return double(m.positions[3 * size_t{c[i]} + k]); };
    double d1[3], d2[3];
    for (int k = 0; k < 3; ++k) d1[k] = p(2, k) - p(0, k), d2[k] = p(3, k) - p(1, k);
    double n[3] = {d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double x : n) m.normals.push_back(float(x / len));
    for (size_t i = 0; i < c.size(); ++i) m.normal_indices.push_back(uint32_t(f));
  }
  EncodeOptions opt;
  opt.quantization_bits = 14;
  opt.normal_bits = 10;
  EncodeReport rep;
  auto e = encode(m, opt, &rep);
  ASSERT_TRUE(e.ok()) << e.status().message;
  EXPECT_LT(rep.bytes_attributes, 2 * m.face_count());
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value().normal_indices.size(), m.normal_indices.size());
  for (size_t f = 0; f < d.value().face_count(); ++f)  // still one normal per face
    for (uint32_t k = d.value().face_offsets[f] + 1; k < d.value().face_offsets[f + 1]; ++k)
      EXPECT_EQ(d.value().normal_indices[k], d.value().normal_indices[d.value().face_offsets[f]]);
}

// The documented bounds (README, --help): a quantized UV in [0, 1] moves at most
// 2048 / (2^B - 1) texels of a 4096 texture; a quantized normal at most 256 / 2^B degrees.
TEST(Attributes, QuantizedErrorsStayWithinTheirBounds) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  Mesh base = qt::torus_grid(40, 30);
  for (uint32_t bits : {6u, 8u, 10u, 12u, 14u}) {
    Mesh m = base;
    for (size_t c = 0; c < m.face_indices.size(); ++c) {
      // The box exactly [0, 1] (its first two entries), so the texel bound is the tight one.
      const float u = c == 0 ? 0.0f : c == 1 ? 1.0f : unit(rng), v = c == 0 ? 0.0f : c == 1 ? 1.0f : unit(rng);
      m.texcoords.insert(m.texcoords.end(), {u, v});
      m.texcoord_indices.push_back(uint32_t(c));
      float n[3] = {gauss(rng), gauss(rng), gauss(rng)};
      const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      m.normals.insert(m.normals.end(), {n[0] / len, n[1] / len, n[2] / len});
      m.normal_indices.push_back(uint32_t(c));
    }
    EncodeOptions opt;
    opt.texcoord_bits = bits, opt.normal_bits = bits;
    EncodeReport rep;
    auto e = encode(m, opt, &rep);
    ASSERT_TRUE(e.ok()) << e.status().message;
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok());
    // Decoded corner k is input corner face_order's; match them through the report.
    double worst_texels = 0, worst_degrees = 0;
    size_t k = 0;
    for (auto [f, rot] : rep.face_order) {
      const uint32_t deg = m.face_degree(f);
      for (uint32_t j = 0; j < deg; ++j, ++k) {
        const uint32_t in = m.face_offsets[f] + (rot + j) % deg;
        const float* a = &m.texcoords[2 * size_t{m.texcoord_indices[in]}];
        const float* b = &d.value().texcoords[2 * size_t{d.value().texcoord_indices[k]}];
        for (int x = 0; x < 2; ++x) worst_texels = std::max(worst_texels, 4096.0 * std::fabs(double(a[x]) - double(b[x])));
        const float* p = &m.normals[3 * size_t{m.normal_indices[in]}];
        const float* q = &d.value().normals[3 * size_t{d.value().normal_indices[k]}];
        // atan2(|p x q|, p . q): acos of a float dot product near 1 would be off by 0.03 degrees.
        const double dot = double(p[0]) * q[0] + double(p[1]) * q[1] + double(p[2]) * q[2];
        const double cx = double(p[1]) * q[2] - double(p[2]) * q[1], cy = double(p[2]) * q[0] - double(p[0]) * q[2],
                     cz = double(p[0]) * q[1] - double(p[1]) * q[0];
        worst_degrees = std::max(worst_degrees, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot) * 180 / M_PI);
      }
    }
    SCOPED_TRACE(std::to_string(bits) + " bits");
    EXPECT_LE(worst_texels, 2048.0 / double((1u << bits) - 1) * 1.0001 + 1e-3);
    EXPECT_LE(worst_degrees, 256.0 / double(1u << bits) + 1e-4);
    EXPECT_GT(worst_degrees, 0.5 * 256.0 / double(1u << bits));  // and the bound is near the truth
  }
}

TEST(Attributes, BadIndicesAreNamed) {
  Mesh m = qt::cube_grid(1);
  m.texcoords = {0, 0, 1, 1};
  m.texcoord_indices.assign(m.face_indices.size(), 0);
  m.texcoord_indices[9] = 7;  // face 3
  auto e = encode(m);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code, Error::kBadIndex);
  EXPECT_EQ(e.status().face, 2);
  EXPECT_NE(e.status().message.find("texture coordinate 8"), std::string::npos) << e.status().message;
  m.texcoord_indices.pop_back();
  EXPECT_EQ(encode(m).status().code, Error::kInvalidArgument);
}

TEST(Attributes, ObjCornerSyntaxRoundTrips) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.25 0\n"
      "vn 0 0 1\nvn 0 0 -1\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
      "f 2//2 5//2 3//2\n"
      "f -4/-1 -3/-2 -1/-3\n";
  auto obj = io::parse_obj(text, "t.obj");
  ASSERT_TRUE(obj.ok()) << obj.status().message;
  const Mesh& m = obj.value().mesh;
  ASSERT_EQ(m.texcoord_indices.size(), 10u);
  EXPECT_EQ(m.texcoord_indices[4], kNoAttribute);  // 2//2
  EXPECT_EQ(m.texcoord_indices[7], 3u);            // -1 of 4 entries
  EXPECT_EQ(m.normal_indices[7], kNoAttribute);
  EXPECT_EQ(m.normal_indices[4], 1u);
  auto again = io::parse_obj(io::write_obj(m), "again.obj");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value().mesh.texcoord_indices, m.texcoord_indices);
  EXPECT_EQ(again.value().mesh.normal_indices, m.normal_indices);
  EXPECT_EQ(again.value().mesh.texcoords, m.texcoords);
  auto bad = io::parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n", "bad.obj");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message.find("bad.obj:5: face references texture coordinate 2"), std::string::npos)
      << bad.status().message;
}

TEST(Attributes, ForgedSectionsNeverCrash) {
  std::mt19937 rng(4);
  Mesh random = qt::torus_grid(5, 4);
  add_attributes(rng, random, 0.3, 0.1, true);
  // And a table on a decimal grid (with -0 and an off-grid value) whose normals repeat four
  // values: forged bytes reach the escapes and the value repeats' ranks (flag bits 5 and 6).
  Mesh grid = qt::torus_grid(12, 10);
  const float dirs[4][3] = {{0.28f, 0.96f, 0}, {0.6f, 0.8f, 0}, {-0.6f, 0.48f, 0.64f}, {0, -0.8f, 0.6f}};
  for (size_t v = 0; v < grid.vertex_count(); ++v) {
    grid.texcoords.push_back(v == 3 ? -0.0f : core::decimal_to_float(int64_t(v % 12), 2));
    grid.texcoords.push_back(v == 7 ? 1e-17f : core::decimal_to_float(int64_t(v / 12), 2));
    const size_t k = rng() % 4;
    grid.normals.insert(grid.normals.end(), dirs[k], dirs[k] + 3);
  }
  grid.texcoord_indices = grid.normal_indices = grid.face_indices;
  for (const Mesh* m : {&random, &grid}) {
    auto e = encode(*m);
    ASSERT_TRUE(e.ok());
    auto c = read_container(e.value());
    ASSERT_TRUE(c.ok());
    ASSERT_EQ(c.value().optional.size(), 1u);
    const int rejected = qt::forged_sweep(rng, e.value(), SectionId::kAttributes, 2000, [](const Mesh& dm, const auto&) {
      // Whatever decodes is consistent: every index within its table.
      for (uint32_t x : dm.texcoord_indices) EXPECT_TRUE(x == kNoAttribute || x < dm.texcoords.size() / 2);
      for (uint32_t x : dm.normal_indices) EXPECT_TRUE(x == kNoAttribute || x < dm.normals.size() / 3);
    });
    EXPECT_GT(rejected, 500);
  }
  auto info = inspect(encode(grid).value());
  ASSERT_TRUE(info.ok());  // the second mesh does take both new codings
  EXPECT_NE(info.value().texcoord_coding.find("decimal grid of 2 digits"), std::string::npos) << info.value().texcoord_coding << " / " << info.value().normal_coding;
  EXPECT_NE(info.value().normal_coding.find("value repeats"), std::string::npos) << info.value().normal_coding;
}

TEST(Attributes, StreamsWithoutThemStayMinorZero) {
  auto e = encode(qt::cube_grid(2));
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e.value()[5], 0);
}

TEST(Attributes, PlyCarriesVertexAndCornerAttributes) {
  std::mt19937 rng(5);
  // Per-vertex texture coordinates and normals -> vertex properties; seams -> face texcoord lists.
  for (double seams : {0.0, 0.3}) {
    Mesh m = qt::torus_grid(5, 4);
    add_attributes(rng, m, seams, 0.0, false);
    if (seams == 0.0) {  // one entry per vertex, in vertex order
      m.texcoords.clear();
      for (size_t v = 0; v < m.vertex_count(); ++v) m.texcoords.insert(m.texcoords.end(), {float(v) / 7, float(v) / 3});
      m.texcoord_indices = m.face_indices;
      m.normals.clear();
      for (size_t v = 0; v < m.vertex_count(); ++v) m.normals.insert(m.normals.end(), {0.5f, float(v), -1});
      m.normal_indices = m.face_indices;
    }
    std::string dropped;
    const std::string ply = io::write_ply(m, &dropped);
    EXPECT_EQ(dropped, "");
    auto back = io::parse_ply(ply, "t.ply");
    ASSERT_TRUE(back.ok()) << back.status().message;
    const Mesh& b = back.value().mesh;
    ASSERT_EQ(b.texcoord_indices.size(), m.face_indices.size());
    for (size_t c = 0; c < m.face_indices.size(); ++c) {
      EXPECT_EQ(b.texcoords[2 * b.texcoord_indices[c]], m.texcoords[2 * m.texcoord_indices[c]]);
      EXPECT_EQ(b.texcoords[2 * b.texcoord_indices[c] + 1], m.texcoords[2 * m.texcoord_indices[c] + 1]);
      if (seams == 0.0) EXPECT_EQ(b.normals[3 * b.normal_indices[c] + 1], m.normals[3 * m.normal_indices[c] + 1]);
    }
  }
  // Corners without a value cannot be written: said, not silent.
  Mesh m = qt::cube_grid(1);
  add_attributes(rng, m, 0.5, 0.3, true);
  std::string dropped;
  io::write_ply(m, &dropped);
  EXPECT_NE(dropped.find("texture coordinates"), std::string::npos);
  EXPECT_NE(dropped.find("normals"), std::string::npos);
}

TEST(Attributes, QuantizedTextureCoordinatesAndOctahedralNormals) {
  std::mt19937 rng(6);
  Mesh m = qt::torus_grid(12, 9);
  add_attributes(rng, m, 0.2, 0.05, true);
  for (float& n : m.normals) n *= 3;  // not unit length: decoded normals are
  for (uint32_t bits : {4u, 8u, 12u, 16u}) {
    EncodeOptions opt;
    opt.texcoord_bits = bits, opt.normal_bits = bits;
    EncodeReport rep;
    auto e = encode(m, opt, &rep);
    ASSERT_TRUE(e.ok()) << e.status().message;
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok()) << d.status().message;
    EXPECT_FALSE(io::compare_roundtrip(m, d.value(), rep).has_value()) << bits;
    // Half a step on the largest side (here 4 units) for texture coordinates; the octahedral
    // step for normals (about 4 / 2^bits per component, with margin).
    EXPECT_LE(rep.texcoord_max_error, 4.0 / double((1u << bits) - 1) / 2 * 1.0001 + 1e-6) << bits;
    EXPECT_LE(rep.normal_max_error, 4.0 / double(1u << bits)) << bits;
    for (size_t i = 0; i + 2 < d.value().normals.size(); i += 3) {
      const float* n = &d.value().normals[i];
      EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-5);
    }
  }
  m.texcoords[3] = std::nanf("");
  EncodeOptions opt;
  opt.texcoord_bits = 10;
  auto bad = encode(m, opt);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message.find("texture coordinate 2 is not finite"), std::string::npos) << bad.status().message;
}

namespace {
// An n x n grid of irregular quads on a gentle bump with the texture map (x, y) / n (a planar
// projection), one entry per vertex.
Mesh bumpy_grid_with_uvs(uint32_t n) {
  Mesh m;
  for (uint32_t j = 0; j <= n; ++j)
    for (uint32_t i = 0; i <= n; ++i) {
      const double x = i + 0.3 * std::sin(1.7 * j + i), y = j + 0.3 * std::cos(1.3 * i + 2 * j);
      m.positions.insert(m.positions.end(), {float(x), float(y), float(0.1 * std::sin(i * 0.3) * std::cos(j * 0.2))});
      m.texcoords.insert(m.texcoords.end(), {float(x / n), float(y / n)});
    }
  m.face_offsets.push_back(0);
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i;
      m.face_indices.insert(m.face_indices.end(), {a, a + 1, a + n + 2, a + n + 1});
      m.face_offsets.push_back(uint32_t(m.face_indices.size()));
    }
  m.texcoord_indices = m.face_indices;
  return m;
}
}  // namespace

TEST(Attributes, GeometricPredictionFollowsTheSurface) {
  // Minor version 2: the UV of a new corner from the 3D shape of its faces. On a planar
  // projection the residuals are mostly the 12-bit rounding of the known corners; the minor-1
  // parallelogram rule misses by the quads' irregularity.
  const Mesh m = bumpy_grid_with_uvs(60);
  for (uint32_t position_bits : {0u, 14u}) {
    EncodeOptions opt;
    opt.quantization_bits = position_bits, opt.texcoord_bits = 12;
    EncodeReport rep;
    auto e = encode(m, opt, &rep);
    ASSERT_TRUE(e.ok()) << e.status().message;
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok()) << d.status().message;
    const auto diff = io::compare_roundtrip(m, d.value(), rep, rep.max_error + 1e-5);
    EXPECT_FALSE(diff.has_value()) << *diff;
    EXPECT_EQ(e.value()[5], 2) << "minor version";
    // The same section with the minor-1 predictors only (no positions given).
    std::vector<uint32_t> rank(rep.vertex_order.size());
    for (uint32_t i = 0; i < rank.size(); ++i) rank[rep.vertex_order[i]] = i;
    uint32_t minor = 0;
    const auto v1 = attr::encode_attributes(m, {rep.face_order, rank}, {12, 0}, {}, &minor, nullptr, nullptr, nullptr, nullptr);
    EXPECT_EQ(minor, 1u);
    EXPECT_LT(double(rep.bytes_attributes), 0.8 * double(v1.size())) << rep.bytes_attributes << " vs " << v1.size();
  }
}

TEST(Attributes, AVertexWithAHundredThousandEntriesDecodesInLinearTime) {
  // A fan whose hub corner has a different texture coordinate in every face: the per-vertex
  // entry lists once took time quadratic in the hub's corner count (a hostile stream could
  // hang the decoder); now every list operation is O(1).
  const uint32_t n = 100000;
  Mesh m;
  m.positions = {0, 0, 0};
  for (uint32_t i = 0; i < n; ++i)
    m.positions.insert(m.positions.end(), {float(std::cos(2 * M_PI * i / n)), float(std::sin(2 * M_PI * i / n)), 0});
  m.face_offsets.push_back(0);
  for (uint32_t i = 1; i <= n; ++i) {
    m.face_indices.insert(m.face_indices.end(), {0, i, i % n + 1});
    m.face_offsets.push_back(uint32_t(m.face_indices.size()));
  }
  for (uint32_t c = 0; c < m.face_indices.size(); ++c) {
    m.texcoord_indices.push_back(c);
    m.texcoords.insert(m.texcoords.end(), {float(c % 977) / 977, float(c % 1013) / 1013});
  }
  EncodeReport rep;
  auto e = encode(m, {}, &rep);
  ASSERT_TRUE(e.ok()) << e.status().message;
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok()) << d.status().message;
  EXPECT_FALSE(io::compare_roundtrip(m, d.value(), rep).has_value());
}

// A mesh split per face (Blender's PLY and flat-shaded exports: a vertex per face corner, each
// with its own UV entry, which its copies at the same position share): a repeated value costs
// a bit or two (FORMAT.md 8.2, same position), not a residual; lossless and quantized alike.
TEST(Attributes, CopiesAtOnePositionRepeatTheirValues) {
  const Mesh grid = qt::torus_grid(20, 12);
  Mesh split;
  for (size_t f = 0; f < grid.face_count(); ++f) {
    std::vector<uint32_t> c;
    for (uint32_t v : grid.face(f)) {
      c.push_back(uint32_t(split.vertex_count()));
      for (int k = 0; k < 3; ++k) split.positions.push_back(grid.positions[3 * size_t{v} + k]);
      // The UV of the grid vertex (one per vertex, shared by its copies).
      split.texcoords.push_back(float(v % 20) / 20.0f), split.texcoords.push_back(float(v / 20) / 12.0f);
      split.texcoord_indices.push_back(uint32_t(split.texcoords.size() / 2 - 1));
    }
    split.add_face(c);
  }
  for (uint32_t bits : {0u, 12u}) {
    SCOPED_TRACE(bits);
    EncodeOptions opt;
    opt.quantization_bits = bits ? 14 : 0;
    opt.texcoord_bits = bits;
    EncodeReport rep;
    auto e = encode(split, opt, &rep);
    ASSERT_TRUE(e.ok()) << e.status().message;
    EXPECT_GT(rep.split_copies, 0u);
    // 960 entries, 240 distinct values: the repeats near a bit, the rest a residual each.
    EXPECT_LT(8 * rep.bytes_attributes, 3 * split.texcoords.size() / 2 + 24 * 240) << rep.bytes_attributes;
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok()) << d.status().message;
    const auto diff = io::compare_roundtrip(split, d.value(), rep, bits ? rep.max_error * 1.0001 + 1e-6 : 0);
    EXPECT_FALSE(diff.has_value()) << *diff;
    ASSERT_EQ(d.value().texcoord_indices.size(), split.texcoord_indices.size());
    if (bits == 0) expect_same_values(split.texcoords, d.value().texcoords);
  }
}

// A table that holds one value at many entries (mirror copies, flat regions, an exporter's
// per-object tables; FORMAT.md 8.2, value repeats): an entry repeating an earlier entry's value
// codes its move-to-front rank among the distinct values, not a residual. 1,200 per-vertex
// normals of 40 distinct random directions, no two vertices at one position.
TEST(Attributes, RepeatedValuesCostTheirRankNotAResidual) {
  Mesh m = qt::torus_grid(40, 30);
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  std::vector<float> distinct;
  for (int i = 0; i < 40; ++i) {
    float n[3] = {g(rng), g(rng), g(rng)};
    const float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (float x : n) distinct.push_back(x / l);
  }
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const size_t d = rng() % 40;
    m.normals.insert(m.normals.end(), &distinct[3 * d], &distinct[3 * d] + 3);
  }
  m.normal_indices = m.face_indices;
  for (uint32_t bits : {0u, 10u}) {
    SCOPED_TRACE(bits);
    EncodeOptions opt;
    opt.normal_bits = bits;
    EncodeReport rep;
    auto e = encode(m, opt, &rep);
    ASSERT_TRUE(e.ok()) << e.status().message;
    // 40 fresh values (lossless: three floats of about 30 bits of noise each), 1,160 repeats of
    // at most 8 bits (a flag and a rank below 40), a bit or less per corner's entry.
    const size_t fresh_bits = bits ? 40 * 24 : 40 * 100;
    EXPECT_LT(8 * rep.bytes_attributes, fresh_bits + 1160 * 8 + m.face_indices.size()) << rep.bytes_attributes;
    auto info = inspect(e.value());
    ASSERT_TRUE(info.ok());
    EXPECT_NE(info.value().normal_coding.find("value repeats"), std::string::npos) << info.value().normal_coding;
    EXPECT_NE(info.value().normal_coding.find(bits ? "octahedral, 10 bits" : "lossless"), std::string::npos)
        << info.value().normal_coding;
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok()) << d.status().message;
    const auto diff = io::compare_roundtrip(m, d.value(), rep, 0);
    if (bits == 0) EXPECT_FALSE(diff.has_value()) << *diff;
    if (bits == 0) expect_same_values(m.normals, d.value().normals);
  }
}

// Lossless values on a decimal grid (FORMAT.md 8.2, flag bit 6): texture coordinates written
// with a few digits (a 0.01 grid here) cost their grid steps, not their float bits, and the
// values off the grid (-0, a 1e-17 residue of an exporter's rotation, pi) come back bit for bit.
TEST(Attributes, DecimalTablesCodeTheirDigitsAndEscapeTheRest) {
  Mesh m = qt::torus_grid(40, 30);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const float u = core::decimal_to_float(int64_t(v % 40), 2), w = core::decimal_to_float(int64_t(v / 40), 2);
    m.texcoords.push_back(u), m.texcoords.push_back(w);
  }
  m.texcoords[0] = -0.0f, m.texcoords[7] = 1.9372012e-17f, m.texcoords[100] = 3.14159265f;
  m.texcoord_indices = m.face_indices;
  EncodeReport rep;
  auto e = encode(m, {}, &rep);
  ASSERT_TRUE(e.ok()) << e.status().message;
  // 1,200 entries on a regular grid: the parallelogram predicts nearly all of them exactly.
  EXPECT_LT(rep.bytes_attributes, 200u) << rep.bytes_attributes;
  auto info = inspect(e.value());  // `quadzip info` says how the table is coded
  ASSERT_TRUE(info.ok());
  EXPECT_NE(info.value().texcoord_coding.find("lossless on a decimal grid of 2 digits"), std::string::npos)
      << info.value().texcoord_coding;
  EXPECT_TRUE(info.value().normal_coding.empty());
  EXPECT_GT(info.value().bytes_texcoords, 0u);
  EXPECT_LT(info.value().bytes_texcoords, info.value().bytes_attributes);
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok()) << d.status().message;
  const auto diff = io::compare_roundtrip(m, d.value(), rep, 0);
  EXPECT_FALSE(diff.has_value()) << *diff;
  expect_same_values(m.texcoords, d.value().texcoords);  // -0 stays -0
}

// A table's entries beyond the corners are bounded by its coded bytes (FORMAT.md 8: T - C <=
// 64 (S + 1)), so a forged count cannot make a few bytes hold 2^28 entries. A real table of
// many unused, equal entries (an exporter's shared table) costs almost nothing coded; the
// encoder pads it to the bound and it still comes back whole.
TEST(Attributes, EntriesBeyondTheCornersAreBoundedByTheSection) {
  Mesh m = qt::torus_grid(6, 4);
  m.texcoord_indices = m.face_indices;
  for (size_t v = 0; v < m.vertex_count(); ++v) m.texcoords.insert(m.texcoords.end(), {float(v % 6) / 6, float(v / 6) / 4});
  const size_t unused = 200000;
  for (size_t i = 0; i < unused; ++i) m.texcoords.insert(m.texcoords.end(), {0.5f, 0.25f});
  EncodeReport rep;
  auto e = encode(m, {}, &rep);
  ASSERT_TRUE(e.ok()) << e.status().message;
  EXPECT_GE(64 * (rep.bytes_attributes + 1), unused);
  EXPECT_LT(rep.bytes_attributes, unused / 64 + 400);
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok()) << d.status().message;
  EXPECT_FALSE(io::compare_roundtrip(m, d.value(), rep).has_value());
  EXPECT_EQ(d.value().texcoords.size(), m.texcoords.size());

  // The same section claiming 2^27 entries: refused before any entry is held.
  Mesh small = qt::torus_grid(6, 4);
  small.texcoord_indices = small.face_indices;
  small.texcoords = std::vector<float>(m.texcoords.begin(), m.texcoords.begin() + 2 * small.vertex_count());
  auto s = encode(small, {});
  ASSERT_TRUE(s.ok());
  auto c = read_container(s.value());
  ASSERT_TRUE(c.ok());
  std::vector<Section> sections = c.value().sections;
  sections.insert(sections.end(), c.value().optional.begin(), c.value().optional.end());
  bool forged = false;
  std::vector<uint8_t> t;
  for (Section& sec : sections) {
    if (sec.id != uint8_t(SectionId::kAttributes)) continue;
    t.assign(sec.bytes.begin(), sec.bytes.end());
    ASSERT_EQ(t[1], small.vertex_count());  // the count, one varint byte
    t.erase(t.begin() + 1);
    t.insert(t.begin() + 1, {0x80, 0x80, 0x80, 0x40});  // 2^27
    sec.bytes = t, forged = true;
  }
  ASSERT_TRUE(forged);
  auto bad = decode(write_container(sections, c.value().major, c.value().minor));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code, Error::kCorrupt) << bad.status().message;
}
