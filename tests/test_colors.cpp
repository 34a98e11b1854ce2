// Vertex colours (docs/FORMAT.md section 11): PLY red/green/blue (bytes or floats) and OBJ
// `v x y z r g b` come back exactly through every method and format 5; hostile colour sections
// never crash.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/float_grid.h"
#include "stream/container.h"
#include "forge.h"
#include "quadzip/io.h"
#include "planar_meshes.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// Smooth colours over the positions (what a scanner's texture gives), as bytes or floats.
void paint(Mesh& m, bool bytes) {
  m.colors.clear();
  for (size_t v = 0; v < m.vertex_count(); ++v)
    for (int a = 0; a < 3; ++a) {
      const double t = 0.5 + 0.5 * std::sin(0.15 * m.positions[3 * v + a] + a);
      m.colors.push_back(bytes ? float(std::floor(255 * t)) : float(t));
    }
}

// minor: 4 for the byte and float modes, 6 for the decimal ones (FORMAT.md 11).
EncodeReport expect_exact(const Mesh& m, const EncodeOptions& opt, const std::string& what, uint8_t minor = 4) {
  EncodeReport rep;
  auto e = encode(m, opt, &rep);
  EXPECT_TRUE(e.ok()) << what << ": " << e.status().message;
  if (!e.ok()) return rep;
  auto plane = inspect(e.value());
  EXPECT_TRUE(plane.ok()) << what;
  if (!plane.ok()) return rep;  // (plane residuals, where the encoder keeps them, need minor 7)
  EXPECT_EQ(e.value()[5], plane.value().residual_plane ? 7 : minor) << what << ": minor version";
  auto d = decode(e.value());
  EXPECT_TRUE(d.ok()) << what << ": " << d.status().message;
  if (!d.ok()) return rep;
  const auto diff = io::compare_roundtrip(m, d.value(), rep, opt.quantization_bits ? rep.max_error * 1.0001 + 1e-6 : 0);
  EXPECT_FALSE(diff.has_value()) << what << ": " << *diff;
  auto info = inspect(e.value());
  EXPECT_TRUE(info.ok() && info.value().colors && info.value().bytes_colors == rep.bytes_colors) << what;
  return rep;
}

}  // namespace

TEST(Colors, EveryMethodCarriesThem) {
  std::mt19937 rng(31);
  for (int i = 0; i < 20; ++i) {
    Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::cube_grid(2 + i % 4), 0.1), 0.3));
    paint(m, i % 2 == 0);
    EncodeOptions opt;
    opt.quantization_bits = i % 3 == 0 ? 12 : 0;
    expect_exact(m, opt, "mesh " + std::to_string(i));
  }
  // Byte colours of a smooth field cost less than their 3 bytes per vertex (here 1.5).
  Mesh big = qt::torus_grid(60, 40);  // vertex i * 40 + j
  big.colors.clear();
  for (uint32_t v = 0; v < big.vertex_count(); ++v)
    for (int a = 0; a < 3; ++a)
      big.colors.push_back(float(std::floor(128 + 100 * std::sin(2 * M_PI * (v / 40) / 60 + a) * std::cos(2 * M_PI * (v % 40) / 40))));
  const EncodeReport rep = expect_exact(big, {}, "smooth");
  EXPECT_LT(double(rep.bytes_colors), 2.0 * double(big.vertex_count())) << rep.bytes_colors << " B for " << big.vertex_count();
  // Messy (a repair section) and delaunay2d.
  Mesh messy = qt::torus_grid(5, 4);
  messy.add_face(std::vector<uint32_t>(messy.face(0).begin(), messy.face(0).end()));  // a duplicate face
  paint(messy, true);
  EXPECT_EQ(expect_exact(messy, {}, "messy").format, kFormatMajor);
  gen2d::Planar p = gen2d::grid(rng, 6, 100, 20, true, gen2d::kAll);
  Mesh planar = gen2d::to_mesh(rng, p, false, gen2d::Coords::kIntegers);
  paint(planar, false);
  EncodeOptions d2;
  d2.method = Method::kDelaunay2D;
  d2.allow_fallback = false;
  EXPECT_EQ(expect_exact(planar, d2, "planar").format, 4u);
  // A colour table of the wrong size is named.
  Mesh bad = qt::cube_grid(1);
  bad.colors = {1, 2, 3};
  auto e = encode(bad);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message.find("3 values per vertex"), std::string::npos) << e.status().message;
}

// OBJ colours as text gives them: bytes / 255 with 6 decimals (MeshLab's), or on a 4-decimal
// grid; each comes back bit for bit, in a fraction of what the same values cost as floats
// (the comparison: the same colours one float step off the grid, which only the float mode
// holds). Values no grid holds (-0, negatives, full-precision floats) stay in the float mode.
TEST(Colors, DecimalTextIsCodedOnItsGrid) {
  Mesh m = qt::torus_grid(40, 30);  // vertex i * 30 + j
  const auto smooth = [&](uint32_t v, int a) {
    return 0.5 + 0.45 * std::sin(2 * M_PI * (v / 30) / 40 + a) * std::cos(2 * M_PI * (v % 30) / 30);
  };
  const auto colors_cost = [&](const std::vector<float>& colors, uint8_t minor, const std::string& coding) {
    Mesh c = m;
    c.colors = colors;
    auto info = inspect(encode(c).value());
    EXPECT_TRUE(info.ok() && info.value().color_coding == coding) << coding << ": " << info.value().color_coding;
    return expect_exact(c, {}, coding, minor).bytes_colors;
  };
  std::vector<float> fractions, decimals;
  for (uint32_t v = 0; v < m.vertex_count(); ++v)
    for (int a = 0; a < 3; ++a) {
      const int64_t k = std::lround(255 * smooth(v, a));
      fractions.push_back(core::decimal_to_float((2 * k * 1000000 + 255) / 510, 6));  // "%.6f" of k / 255
      decimals.push_back(core::decimal_to_float(std::lround(1e4 * smooth(v, a)), 4));
    }
  EXPECT_EQ(fractions[3 * 7], io::parse_obj("v 0 0 0 " + std::to_string(fractions[3 * 7]) + " 0 0\n", "x").value().mesh.colors[0]);
  const auto off_grid = [](std::vector<float> c) {
    for (float& x : c) x = std::nextafter(x, 2.0f);
    return c;
  };
  const size_t f = colors_cost(fractions, 6, "bytes / 255, 6 decimals"), f_off = colors_cost(off_grid(fractions), 4, "floats");
  const size_t d = colors_cost(decimals, 6, "decimal grid, 4 decimals"), d_off = colors_cost(off_grid(decimals), 4, "floats");
  EXPECT_LT(3 * f, f_off) << f << " B on the grid, " << f_off << " off it";
  EXPECT_LT(3 * d, 2 * d_off) << d << " B on the grid, " << d_off << " off it";
  // k / 255.0f itself (a binary exporter's floats) is a byte fraction too.
  std::vector<float> quotients;
  for (float x : fractions) quotients.push_back(float(std::lround(x * 255)) / 255.0f);
  EXPECT_LT(3 * colors_cost(quotients, 6, "bytes / 255.0f"), f_off);
  // -0 and a negative value keep the float mode, exactly.
  std::vector<float> signs = decimals;
  signs[4] = -0.0f, signs[10] = -0.25f;
  colors_cost(signs, 4, "floats");  // (-0 and a negative value)
}

TEST(Colors, PlyAndObjReadAndWriteThem) {
  Mesh m = qt::cube_grid(2);
  paint(m, true);
  for (bool bytes : {true, false}) {
    if (!bytes) paint(m, false);
    const std::string ply = io::write_ply(m);
    EXPECT_NE(ply.find(bytes ? "property uchar red" : "property float red"), std::string::npos);
    auto back = io::parse_ply(ply, "c.ply");
    ASSERT_TRUE(back.ok()) << back.status().message;
    EXPECT_EQ(back.value().mesh.colors, m.colors);
    EXPECT_TRUE(back.value().warnings.empty());
    auto obj = io::parse_obj(io::write_obj(m), "c.obj");
    ASSERT_TRUE(obj.ok());
    EXPECT_EQ(obj.value().mesh.colors, m.colors);
  }
  // ASCII PLY with diffuse_* names; an alpha channel is dropped with a warning.
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar diffuse_red\nproperty uchar diffuse_green\nproperty uchar diffuse_blue\nproperty uchar alpha\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n";
  auto a = io::parse_ply(ascii, "a.ply");
  ASSERT_TRUE(a.ok()) << a.status().message;
  EXPECT_EQ(a.value().mesh.colors, (std::vector<float>{255, 0, 0, 0, 255, 0, 0, 0, 255}));
  ASSERT_EQ(a.value().warnings.size(), 1u);
  EXPECT_NE(a.value().warnings[0].find("vertex.alpha"), std::string::npos);
  // OBJ: colours only when every vertex has one; `v x y z w` said, not silent.
  auto partial = io::parse_obj("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0 1\nf 1 2 3\n", "p.obj");
  ASSERT_TRUE(partial.ok());
  EXPECT_TRUE(partial.value().mesh.colors.empty());
  ASSERT_EQ(partial.value().warnings.size(), 1u);
  EXPECT_NE(partial.value().warnings[0].find("2 of 3 vertices have a colour"), std::string::npos);
  auto w = io::parse_obj("v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nf 1 2 3\n", "w.obj");
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(w.value().warnings.size(), 1u);
  EXPECT_NE(w.value().warnings[0].find("not a colour"), std::string::npos);
  auto broken = io::parse_obj("v 0 0 0 1 x 0\n", "b.obj");
  EXPECT_FALSE(broken.ok());
}

TEST(Colors, ForgedSectionsNeverCrash) {
  std::mt19937 rng(32);
  Mesh m = qt::torus_grid(6, 5);
  paint(m, true);
  auto e = encode(m);
  ASSERT_TRUE(e.ok());
  const int rejected = qt::forged_sweep(rng, e.value(), SectionId::kColors, 2000, [](const Mesh& dm, const auto& t) {
    if (t.empty()) return;  // an empty section reads as none
    ASSERT_EQ(dm.colors.size(), dm.positions.size());
    if (t[0] == 1)  // byte mode
      for (float x : dm.colors) ASSERT_TRUE(x >= 0 && x <= 255 && x == std::floor(x));
  });
  EXPECT_GT(rejected, 300);
  // The decimal modes: a byte fraction decodes to one of the 256 values of its decimals, and
  // more than 9 decimals are refused.
  Mesh f = qt::torus_grid(6, 5);
  f.colors.clear();
  for (size_t v = 0; v < 3 * f.vertex_count(); ++v) f.colors.push_back(core::decimal_to_float((2 * int64_t(v % 256) * 1000000 + 255) / 510, 6));
  auto ef = encode(f);
  ASSERT_TRUE(ef.ok());
  ASSERT_EQ(ef.value()[5], 6);
  const int refused = qt::forged_sweep(rng, ef.value(), SectionId::kColors, 2000, [](const Mesh& dm, const auto& t) {
    if (t.size() < 2 || t[0] != 3) return;
    ASSERT_LE(t[1], 9) << "more than 9 decimals decoded";
    for (float x : dm.colors) ASSERT_TRUE(x >= 0 && x <= 1) << x;
  });
  EXPECT_GT(refused, 300);
}

// Colours at 8 bits (EncodeOptions::color_bits): unit-scale colours become k / 255.0f, byte-scale
// ones whole numbers, each within the reported bound (1/510, 1/2) and smaller than lossless;
// out-of-range values are clamped, NaN becomes 0; compare_roundtrip accepts them within the
// bound (and only then); any other bit count is refused.
TEST(Colors, EightBitsKeepEachColourWithinHalfAStep) {
  std::mt19937 rng(33);
  Mesh m = qt::relabel(rng, qt::torus_grid(30, 20));
  paint(m, false);
  for (float& c : m.colors) c = std::round(c * 1e6f) / 1e6f;  // 6-decimal text, not bytes / 255
  Mesh bytes = m;
  paint(bytes, true);
  for (float& c : bytes.colors) c += 0.25f;  // byte scale, off the whole numbers
  for (const Mesh* mesh : {&m, &bytes}) {
    const bool unit = mesh == &m;
    SCOPED_TRACE(unit ? "unit scale" : "byte scale");
    EncodeOptions lossless, opt;
    opt.color_bits = 8;
    EncodeReport exact, rep;
    auto a = encode(*mesh, lossless, &exact);
    auto e = encode(*mesh, opt, &rep);
    ASSERT_TRUE(a.ok() && e.ok());
    EXPECT_LT(rep.bytes_colors, exact.bytes_colors);
    EXPECT_EQ(rep.color_bits, 8u);
    EXPECT_GT(rep.color_max_error, 0.0);
    EXPECT_LE(rep.color_max_error, unit ? 1.0 / 510 + 1e-7 : 0.5);
    EXPECT_EQ(inspect(e.value()).value().color_coding, unit ? "bytes / 255.0f" : "bytes");
    auto d = decode(e.value());
    ASSERT_TRUE(d.ok());
    for (size_t i = 0; i < d.value().vertex_count(); ++i)
      for (int k = 0; k < 3; ++k) {
        const float x = mesh->colors[3 * size_t{rep.vertex_order[i]} + k], y = d.value().colors[3 * i + k];
        EXPECT_LE(std::fabs(double(x) - double(y)), rep.color_max_error);
        const float byte = unit ? y * 255.0f : y;
        EXPECT_EQ(byte, std::round(byte));
      }
    EXPECT_FALSE(io::compare_roundtrip(*mesh, d.value(), rep).has_value());
    EncodeReport strict = rep;
    strict.color_bits = 0;  // as if lossless: the changed colours are named
    EXPECT_TRUE(io::compare_roundtrip(*mesh, d.value(), strict).has_value());
  }
  // Clamped: below 0, above the scale, NaN.
  Mesh odd = m;
  odd.colors[0] = -0.5f, odd.colors[1] = 1.0f, odd.colors[2] = std::nanf("");
  EncodeOptions opt;
  opt.color_bits = 8;
  EncodeReport rep;
  auto e = encode(odd, opt, &rep);
  ASSERT_TRUE(e.ok());
  auto d = decode(e.value());
  ASSERT_TRUE(d.ok());
  size_t first = 0;
  while (rep.vertex_order[first] != 0) ++first;
  EXPECT_EQ(d.value().colors[3 * first], 0.0f);
  EXPECT_EQ(d.value().colors[3 * first + 1], 1.0f);
  EXPECT_EQ(d.value().colors[3 * first + 2], 0.0f);
  opt.color_bits = 7;
  auto bad = encode(m, opt);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code, Error::kInvalidArgument);
  EXPECT_NE(bad.status().message.find("colour quantization"), std::string::npos);
}
