// quadzip::PartEncoder: a mesh fed part by part (the faces of a decoded stream in parts, cut
// in file order, as a PLY from `quadzip decompress` gives them) comes back exactly, lossless
// and quantized, in the same bytes for every thread count and about the size encode() makes;
// bad faces are named by their index in the whole mesh, messy parts and symmetric meshes
// refused, so that the caller encodes the mesh whole.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "chunks/chunked_testing.h"
#include "quadzip/io.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

// The faces of m in runs of `run` faces, fed to a PartEncoder.
Result<std::vector<uint8_t>> encode_in_runs(const Mesh& m, uint32_t run, const EncodeOptions& o, EncodeReport* report) {
  PartEncoder pe(m.positions, o, report != nullptr);
  for (size_t first = 0; first < m.face_count(); first += run) {
    const size_t last = std::min<size_t>(m.face_count(), first + run);
    std::vector<uint32_t> offsets;
    for (size_t f = first; f <= last; ++f) offsets.push_back(m.face_offsets[f] - m.face_offsets[first]);
    const std::span<const uint32_t> corners(m.face_indices.data() + m.face_offsets[first], offsets.back());
    if (auto s = pe.add(offsets, corners)) return *s;
  }
  return pe.finish(report);
}

// A mesh as a stream in parts decodes it: its faces part by part, each part's in its order.
Mesh decoded_in_parts(const Mesh& m, uint32_t part_faces, uint32_t bits, std::vector<uint8_t>* bytes) {
  chunks::keep_parts_for_testing(true);
  EncodeOptions o;
  o.part_faces = part_faces, o.quantization_bits = bits;
  auto e = encode(m, o);
  chunks::keep_parts_for_testing(false);
  EXPECT_TRUE(e.ok());
  *bytes = e.value();
  return decode(e.value()).value();
}

}  // namespace

TEST(PartEncoder, PartsInFileOrderComeBackExactly) {
  std::mt19937 rng(41);
  Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::jittered_torus(rng, 90, 0.2), 0.05));
  // and vertices no face uses, which the last part takes
  for (int i = 0; i < 5; ++i) m.positions.insert(m.positions.end(), {float(i), 7.5f, -2.0f});
  for (uint32_t bits : {0u, 14u}) {
    std::vector<uint8_t> original;
    const Mesh file = decoded_in_parts(m, 1000, bits, &original);
    ASSERT_EQ(file.vertex_count(), m.vertex_count());
    EncodeOptions o;
    o.quantization_bits = bits;
    std::vector<uint8_t> first;
    for (uint32_t threads : {1u, 2u, 3u}) {
      o.threads = threads;
      EncodeReport report;
      auto s = encode_in_runs(file, 1000, o, &report);
      ASSERT_TRUE(s.ok()) << s.status().message;
      if (threads == 1) first = s.value();
      EXPECT_EQ(s.value(), first) << bits << " bits, " << threads << " threads: not the same bytes";
      EXPECT_EQ(report.parts, (file.face_count() + 999) / 1000);
      EXPECT_EQ(report.bytes_total, s.value().size());
      auto back = decode(s.value());
      ASSERT_TRUE(back.ok()) << back.status().message;
      const double tol = bits ? report.max_error + 8 * 0x1p-24 : 0;
      auto diff = io::compare_roundtrip(file, back.value(), report, tol);
      EXPECT_FALSE(diff.has_value()) << bits << " bits: " << diff.value_or("");
      auto info = inspect(s.value());
      ASSERT_TRUE(info.ok());
      EXPECT_EQ(info.value().parts, report.parts);
      // the same parts as the stream the file came from: about its size (each part's border
      // is as long; a quantized file's grid is its own box, a hair smaller)
      EXPECT_LT(double(s.value().size()), 1.02 * double(original.size())) << bits << " bits";
    }
    // Without the orders the stream is the same.
    EXPECT_EQ(encode_in_runs(file, 1000, o, nullptr).value(), first);
  }
}

// Any cut of any mesh (runs of a few faces, with pinched borders, components split, isolated
// vertices) comes back exactly: the parts need not be compact, only then cost more.
TEST(PartEncoder, AnyCutOfEveryKindOfMeshComesBackExactly) {
  std::mt19937 rng(2212);
  int checked = 0;
  for (const auto& [what, m] : qt::every_kind_of_mesh(rng))
    for (uint32_t run : {7u, 120u}) {
      if (m.face_count() <= 2 * run) continue;
      for (uint32_t bits : {0u, 12u}) {
        SCOPED_TRACE(what + ", runs of " + std::to_string(run) + ", " + std::to_string(bits) + " bits");
        EncodeOptions o;
        o.quantization_bits = bits;
        o.threads = 2;
        EncodeReport report;
        auto s = encode_in_runs(m, run, o, &report);
        if (!s.ok() && s.status().message.find("mirror-symmetric") != std::string::npos) continue;
        ASSERT_TRUE(s.ok()) << s.status().message;
        auto back = decode(s.value());
        ASSERT_TRUE(back.ok()) << back.status().message;
        float extent = 0;
        for (float x : m.positions) extent = std::max(extent, std::fabs(x));
        const double tol = bits ? report.max_error + 2 * double(extent) * 0x1p-24 : 0;
        auto diff = io::compare_roundtrip(m, back.value(), report, tol);
        EXPECT_FALSE(diff.has_value()) << diff.value_or("");
        EXPECT_EQ(inspect(s.value()).value().parts, (m.face_count() + run - 1) / run);
        ++checked;
      }
    }
  EXPECT_GE(checked, 20);
}

TEST(PartEncoder, BadFacesAreNamedInTheWholeMesh) {
  Mesh m = qt::torus_grid(40, 30);
  std::mt19937 rng(5);
  for (float& x : m.positions) x += std::uniform_real_distribution<float>(-0.3f, 0.3f)(rng);
  const std::vector<uint32_t> offsets{0, 4, 8}, first{0, 1, 2, 3, 4, 5, 6, 7};
  {
    PartEncoder pe(m.positions);
    ASSERT_FALSE(pe.add(offsets, first));
    const std::vector<uint32_t> bad{0, 1, 2, 3, 4, 5, 6, 99999};
    auto s = pe.add(offsets, bad);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->code, Error::kBadIndex);
    EXPECT_EQ(s->face, 3);  // the fourth face of the mesh, the second of its part
    EXPECT_NE(s->message.find("face 4 references vertex 100000"), std::string::npos) << s->message;
    EXPECT_TRUE(pe.add(offsets, first).has_value()) << "an error sticks";
    EXPECT_FALSE(pe.finish().ok());
  }
  {
    PartEncoder pe(m.positions);
    const std::vector<uint32_t> two{0, 4, 6};
    auto s = pe.add(two, std::vector<uint32_t>{0, 1, 2, 3, 4, 5});
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->code, Error::kDegenerateFace);
    EXPECT_EQ(s->face, 1);
  }
  {
    PartEncoder pe(m.positions);  // offsets past the corners, or going back: refused, not read
    auto s = pe.add(std::vector<uint32_t>{0, 100, 8}, first);
    ASSERT_TRUE(s.has_value());
    EXPECT_NE(s->message.find("face offsets"), std::string::npos) << s->message;
    PartEncoder again(m.positions);
    EXPECT_TRUE(again.add(std::vector<uint32_t>{0, 6, 4, 8}, first).has_value());
  }
  {
    PartEncoder pe(m.positions);
    EXPECT_FALSE(pe.add(offsets, first));
    auto s = pe.finish();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.status().message.find("fewer than two parts"), std::string::npos);
  }
}

// A part the strict coder refuses (here a non-manifold edge inside it) is named; the caller
// then codes the mesh whole (encode() repairs it).
TEST(PartEncoder, MessyPartsAndSymmetricMeshesAreRefused) {
  std::mt19937 rng(9);
  Mesh m = qt::jittered_torus(rng, 40, 0.2);
  std::vector<uint32_t> offsets(m.face_offsets.begin(), m.face_offsets.begin() + 801);
  std::vector<uint32_t> corners(m.face_indices.begin(), m.face_indices.begin() + 3200);
  // a third face on the first face's first edge
  const uint32_t a = corners[0], b = corners[1];
  corners.insert(corners.end(), {a, b, uint32_t(m.vertex_count() - 1)});
  offsets.push_back(uint32_t(corners.size()));
  PartEncoder pe(m.positions);
  auto s = pe.add(offsets, corners);
  if (!s) s = pe.add(std::vector<uint32_t>{0, 4}, std::span<const uint32_t>(m.face_indices).subspan(3200, 4));
  if (!s) {
    auto f = pe.finish();
    if (!f.ok()) s = f.status();
  }
  ASSERT_TRUE(s.has_value()) << "a non-manifold edge was coded";
  EXPECT_NE(s->message.find("part 1: "), std::string::npos) << s->message;
  EXPECT_EQ(s->face, -1);

  Mesh grid = qt::torus_grid(60, 40);  // on a real torus, rounded: symmetric, smaller whole
  for (uint32_t i = 0; i < 60; ++i)
    for (uint32_t j = 0; j < 40; ++j) {
      const double u = 6.283185307179586 * i / 60, v = 6.283185307179586 * j / 40, ring = 3 + std::cos(v);
      const double p[3] = {ring * std::cos(u), ring * std::sin(u), std::sin(v)};
      for (int k = 0; k < 3; ++k) grid.positions[3 * (size_t{i} * 40 + j) + k] = float(std::round(p[k] * 1000) / 1000);
    }
  PartEncoder sym(grid.positions);
  auto r = sym.add(std::vector<uint32_t>{0, 4}, std::span<const uint32_t>(grid.face_indices).subspan(0, 4));
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->message.find("mirror-symmetric"), std::string::npos) << r->message;
}

// Parts are coded on threads while the caller adds more: the error reported is the first in
// the parts' order (a part that fails to code before a later part's bad face), on any thread
// count, and every call after it returns it again.
TEST(PartEncoder, TheFirstFailingPartIsTheOneNamed) {
  std::mt19937 rng(5);
  const Mesh m = qt::jittered_torus(rng, 40, 0.2);  // 1,600 quads: 8 runs of 200
  auto run = [&](uint32_t r) {
    std::vector<uint32_t> offsets, corners;
    for (uint32_t f = 200 * r; f <= 200 * (r + 1); ++f) offsets.push_back(m.face_offsets[f] - m.face_offsets[200 * r]);
    corners.assign(m.face_indices.begin() + m.face_offsets[200 * r], m.face_indices.begin() + m.face_offsets[200 * (r + 1)]);
    return std::pair(offsets, corners);
  };
  for (uint32_t threads : {1u, 2u, 3u}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    EncodeOptions o;
    o.threads = threads;
    PartEncoder pe(m.positions, o);
    std::optional<Status> s;
    for (uint32_t r = 0; r < 8 && !s; ++r) {
      auto [offsets, corners] = run(r);
      if (r == 2) {  // a third face on the part's first edge: refused when the part is coded
        corners.insert(corners.end(), {corners[0], corners[1], corners[6]});
        offsets.push_back(uint32_t(corners.size()));
      }
      if (r == 5) corners[9] = uint32_t(m.vertex_count());  // no such vertex: refused at once
      s = pe.add(offsets, corners);
    }
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->message.rfind("part 3: ", 0), 0u) << s->message;
    EXPECT_EQ(s->face, -1);
    auto again = pe.finish();
    ASSERT_FALSE(again.ok());
    EXPECT_EQ(again.status().message, s->message);
  }
}
