// Streams in parts (EncodeOptions::part_faces, docs/FORMAT.md "Parts"): exact round trips on
// every kind of mesh with small parts, the same bytes and the same mesh for every thread count,
// the strict coder's refusals kept, and forged parts sections refused or decoded safely.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "chunks/chunked_testing.h"
#include "quadzip/io.h"
#include "forge.h"
#include "random_meshes.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

struct Coded {
  std::vector<uint8_t> bytes;
  EncodeReport report;
};

// keep: the parts even where the whole mesh codes smaller (chunked_testing.h).
Coded encode_parts(const Mesh& m, uint32_t part_faces, uint32_t bits = 0, uint32_t threads = 1,
                   ResidualCoding residuals = ResidualCoding::kAuto, bool keep = true) {
  chunks::keep_parts_for_testing(keep);
  EncodeOptions o;
  o.part_faces = part_faces;
  o.quantization_bits = bits;
  o.threads = threads;
  o.residual_coding = residuals;
  Coded c;
  auto e = encode(m, o, &c.report);
  chunks::keep_parts_for_testing(false);
  EXPECT_TRUE(e.ok()) << e.status().message;
  if (e.ok()) c.bytes = std::move(e.value());
  return c;
}

// Decodes with 1 and 3 threads (the same mesh), compares with the input; returns the facts.
StreamInfo expect_parts_roundtrip(const Mesh& m, const std::string& what, uint32_t part_faces, uint32_t bits = 0,
                                  ResidualCoding residuals = ResidualCoding::kAuto) {
  const Coded c = encode_parts(m, part_faces, bits, 2, residuals);
  if (c.bytes.empty()) return {};
  EXPECT_EQ(encode_parts(m, part_faces, bits, 1, residuals).bytes, c.bytes) << what << ": threads changed the stream";
  auto one = decode(c.bytes);
  DecodeOptions three_threads;
  three_threads.threads = 3;
  auto three = decode(c.bytes, three_threads);
  EXPECT_TRUE(one.ok() && three.ok()) << what << ": " << (one.ok() ? "" : one.status().message);
  if (!one.ok() || !three.ok()) return {};
  EXPECT_EQ(one.value().positions, three.value().positions) << what;
  EXPECT_EQ(one.value().face_indices, three.value().face_indices) << what;
  EXPECT_EQ(one.value().face_offsets, three.value().face_offsets) << what;
  float extent = 0;
  for (float x : m.positions) extent = std::max(extent, std::fabs(x));
  const double tol = bits ? c.report.max_error + 2 * double(extent) * 0x1p-24 : 0;
  auto diff = io::compare_roundtrip(m, one.value(), c.report, tol);
  EXPECT_FALSE(diff.has_value()) << what << " (" << bits << " bits): " << diff.value_or("");
  auto info = inspect(c.bytes);
  EXPECT_TRUE(info.ok()) << what;
  if (!info.ok()) return {};
  EXPECT_EQ(info.value().parts, c.report.parts) << what;
  EXPECT_EQ(info.value().faces, m.face_count()) << what;
  EXPECT_EQ(info.value().vertices, m.vertex_count()) << what;
  return info.value();
}

}  // namespace

// Tori, open grids, holes, many components, triangles and n-gons, isolated vertices, shuffled
// ids; parts from a handful of faces (many pinched borders) to a few hundred; lossless,
// quantized, adaptive and table residuals.
TEST(Parts, EveryKindOfMeshComesBackExactly) {
  std::mt19937 rng(2212);
  const std::vector<std::pair<std::string, Mesh>> meshes = qt::every_kind_of_mesh(rng);
  int checked = 0;
  for (const auto& [what, m] : meshes)
    for (uint32_t part_faces : {5u, 40u, 300u}) {
      if (m.face_count() <= 2 * part_faces) continue;
      SCOPED_TRACE(what + ", parts of " + std::to_string(part_faces));
      const StreamInfo lossless = expect_parts_roundtrip(m, what, part_faces);
      EXPECT_GT(lossless.parts, 1u);
      EXPECT_EQ(lossless.format_minor, lossless.residual_plane ? 7u : 5u);  // parts; plane residuals
      expect_parts_roundtrip(m, what, part_faces, 14);
      expect_parts_roundtrip(m, what, part_faces, 9, ResidualCoding::kTables);
      ++checked;
    }
  EXPECT_GE(checked, 20);
}

// Below the threshold nothing changes: the stream is the one without parts.
TEST(Parts, SmallMeshesAreCodedWhole) {
  const Mesh m = qt::torus_grid(40, 30);  // 1,200 faces
  const Coded whole = encode_parts(m, 0);
  EXPECT_EQ(encode_parts(m, 600).bytes, whole.bytes);  // not more than twice 600
  EXPECT_EQ(encode_parts(m, 600).report.parts, 0u);
  EXPECT_GT(encode_parts(m, 599).report.parts, 0u);
  EXPECT_EQ(inspect(whole.bytes).value().format_minor, 0u);
}

// Texture coordinates, normals, OBJ tags and colours ride on the mesh as decoded: parts keep them.
TEST(Parts, AttributesMetadataAndColoursSurvive) {
  // (Not symmetric ones, which are coded whole.)
  for (auto [name, part_faces] : {std::pair{"osd_catmark_lefthanded.obj", 50u}, {"alec_horse.obj", 20000u}}) {
    SCOPED_TRACE(name);
    auto obj = io::read_obj(std::string(QZ_CORPUS_DIR "/") + name);
    ASSERT_TRUE(obj.ok()) << name;
    Mesh m = obj.value().mesh;
    m.colors.resize(m.positions.size());
    for (size_t i = 0; i < m.colors.size(); ++i) m.colors[i] = float(i % 7) / 7.0f;
    const StreamInfo info = expect_parts_roundtrip(m, name, part_faces);
    EXPECT_GT(info.parts, 2u) << name;
    EXPECT_TRUE(info.colors) << name;
  }
}

// Messy input goes through the repair path as a whole (its pieces in parts), or is welded
// (gravgen's touching sheets are copies of vertices: welded it is clean, and in parts), and
// the strict coder still refuses it naming the element, whatever the parts.
TEST(Parts, MessyMeshesAreRepairedOrRefusedAsAWhole) {
  for (const char* name : {"igl_truck.obj", "cino_gravgen.obj"}) {
    auto obj = io::read_obj(std::string(QZ_CORPUS_DIR "/") + name);
    ASSERT_TRUE(obj.ok()) << name;
    const Mesh& m = obj.value().mesh;
    EncodeOptions strict;
    strict.repair = false;
    strict.part_faces = 100;
    auto refused = encode(m, strict);
    EXPECT_FALSE(refused.ok()) << name;
    if (!refused.ok()) EXPECT_GE(refused.status().face, 0) << name;
    const StreamInfo info = expect_parts_roundtrip(m, name, 100);
    EXPECT_TRUE(info.repaired || info.split_copies > 0) << name;
    EXPECT_GT(info.parts, 2u) << name;
    expect_parts_roundtrip(m, name, 100, 14);
  }
}

// A pole (a vertex of thousands of faces, here a fan of triangles ringed by quads, stored in
// random order) goes through the sorted paths of the edge pairing, the fan splitting of every
// part it touches and the triangles' twins: exact round trips, the same bytes on 1 and 2 threads.
TEST(Parts, PolesComeBackExactly) {
  const uint32_t n = 3000;
  qt::Faces faces;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t a = 1 + i, b = 1 + (i + 1) % n;
    faces.push_back({0, a, b});
    faces.push_back({a, a + n, b + n, b});
  }
  std::mt19937 rng(5);
  Mesh pole = qt::relabel(rng, qt::make_mesh(1 + 2 * n, faces));
  for (size_t v = 0; v < pole.vertex_count(); ++v)  // not mirror-symmetric
    for (int k = 0; k < 3; ++k) pole.positions[3 * v + k] += 0.001f * float(rng() % 1000);
  const StreamInfo info = expect_parts_roundtrip(pole, "pole", 200);
  EXPECT_GT(info.parts, 10u);
  expect_parts_roundtrip(pole, "pole", 200, 14);
}

// A progress line hears of every part as it is coded, one call at a time, on any thread count.
TEST(Parts, EncodeReportsEachPart) {
  std::mt19937 rng(9);
  const Mesh m = qt::relabel(rng, qt::torus_grid(60, 40));
  for (uint32_t threads : {1u, 2u}) {
    EncodeOptions o;
    o.part_faces = 256;
    o.threads = threads;
    std::vector<uint32_t> done;
    uint32_t parts = 0;
    o.on_part = [&](uint32_t d, uint32_t n) { done.push_back(d), parts = n; };
    chunks::keep_parts_for_testing(true);
    EncodeReport rep;
    auto e = encode(m, o, &rep);
    chunks::keep_parts_for_testing(false);
    ASSERT_TRUE(e.ok()) << e.status().message;
    EXPECT_EQ(parts, rep.parts) << threads;
    ASSERT_EQ(done.size(), rep.parts) << threads;
    for (uint32_t i = 0; i < done.size(); ++i) EXPECT_EQ(done[i], i + 1) << threads;
  }
}

// A mirror-symmetric mesh is coded whole: its mirror copies find partners anywhere.
// Large enough (65,536 vertices and up), the test runs on threads: the same answer.
TEST(Parts, MirrorSymmetricMeshesAreCodedWhole) {
  for (auto [n, m, part_faces] : {std::tuple{60u, 40u, 100u}, std::tuple{330u, 200u, 8192u}}) {
    Mesh sym = qt::torus_grid(n, m);
    for (uint32_t i = 0; i < n; ++i)
      for (uint32_t j = 0; j < m; ++j) {
        const double u = 6.283185307179586 * i / n, v = 6.283185307179586 * j / m, ring = 3 + std::cos(v);
        const double p[3] = {ring * std::cos(u), ring * std::sin(u), std::sin(v)};
        for (int k = 0; k < 3; ++k) sym.positions[3 * (size_t{i} * m + j) + k] = float(std::round(p[k] * 1000) / 1000);
      }
    for (uint32_t threads : {1u, 2u}) {
      const Coded c = encode_parts(sym, part_faces, 0, threads);
      EXPECT_EQ(c.report.parts, 0u) << n << " x " << m << ", " << threads << " threads";
      EXPECT_NE(inspect(c.bytes).value().mirror_axis, 0u) << n << " x " << m << ", " << threads << " threads";
    }
    // Jittered, it is no longer symmetric: cut into parts, on threads as on one.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> jitter(-0.01f, 0.01f);
    for (float& x : sym.positions) x += jitter(rng);
    if (n * m >= 65536)
      for (uint32_t threads : {1u, 2u}) EXPECT_GT(encode_parts(sym, part_faces, 14, threads).report.parts, 1u) << threads;
  }
}

// Parts cost little: at most 3 % over the whole-mesh stream at 100k faces, in the default
// parts (docs/BENCHMARKS_SCALE.md has the figures at 1M): a torus jittered by a fifth of an edge.
TEST(Parts, CostAFewPercent) {
  std::mt19937 rng(7);
  Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::jittered_torus(rng, 320, 0.2), 0.02));
  ASSERT_GT(m.face_count(), 2 * kDefaultPartFaces);
  for (uint32_t bits : {0u, 14u}) {
    const Coded whole = encode_parts(m, 0, bits), parts = encode_parts(m, kDefaultPartFaces, bits);
    EXPECT_EQ(parts.report.parts, 4u);
    EXPECT_LE(double(parts.bytes.size()), 1.03 * double(whole.bytes.size())) << bits << " bits";
    EXPECT_GT(parts.bytes.size(), whole.bytes.size()) << bits << " bits";  // (not free: borders cost)
    // Left to choose, the encoder keeps so few parts only if they cost at most 1 % more.
    const Coded chosen = encode_parts(m, kDefaultPartFaces, bits, 1, ResidualCoding::kAuto, false);
    const bool parts_pay = 100 * parts.bytes.size() <= 101 * whole.bytes.size();
    EXPECT_EQ(chosen.report.parts, parts_pay ? 4u : 0u) << bits << " bits";
    EXPECT_EQ(chosen.bytes.size(), parts_pay ? parts.bytes.size() : whole.bytes.size()) << bits << " bits";
  }
}

// Very compressible meshes (under a byte per face) are coded whole too, and the smaller kept
// unless the parts cost at most 3 % more: a smooth, regular grid (sheared, so not symmetric).
TEST(Parts, VeryCompressibleMeshesKeepTheSmallerCoding) {
  Mesh grid = qt::plane_grid(300, 300);
  for (uint32_t i = 0; i <= 300; ++i)
    for (uint32_t j = 0; j <= 300; ++j) {
      float* p = &grid.positions[3 * (size_t{i} * 301 + j)];
      p[0] = float(i) + float(i * i) / 1024, p[1] = float(j) + float(j * j) / 2048, p[2] = float(i + j) / 4;
    }
  int whole_kept = 0;
  for (uint32_t bits : {0u, 14u}) {
    SCOPED_TRACE(bits);
    const Coded whole = encode_parts(grid, 0, bits);
    const Coded kept = encode_parts(grid, 20000, bits, 1, ResidualCoding::kAuto, false);
    const Coded parts = encode_parts(grid, 20000, bits);
    ASSERT_GT(parts.report.parts, 2u);
    const size_t coded = parts.report.bytes_connectivity + parts.report.bytes_geometry;
    const size_t coded_whole = whole.report.bytes_connectivity + whole.report.bytes_geometry;
    const bool keep_whole = coded < grid.face_count() && 100 * coded > 103 * coded_whole;
    EXPECT_EQ(kept.bytes, keep_whole ? whole.bytes : parts.bytes);
    whole_kept += keep_whole;
  }
  EXPECT_GE(whole_kept, 1);  // (the rule has something to decide here)
}

// Forged parts sections, part connectivity and geometry: an error or a valid mesh, never a
// crash or an index out of range; truncated streams are refused.
TEST(Parts, ForgedPartsAreRefusedOrDecodeSafely) {
  std::mt19937 rng(31);
  const Mesh m = qt::relabel(rng, qt::delete_faces(rng, qt::torus_grid(30, 30), 0.03));
  for (uint32_t bits : {0u, 12u}) {
    const Coded c = encode_parts(m, 60, bits);
    ASSERT_GT(c.report.parts, 2u);
    auto check = [&](const Mesh& d, const std::vector<uint8_t>&) {
      const size_t nv = d.vertex_count();
      ASSERT_EQ(d.positions.size(), 3 * nv);
      for (uint32_t v : d.face_indices) ASSERT_LT(v, nv);
      if (!d.face_offsets.empty()) ASSERT_EQ(d.face_offsets.back(), d.face_indices.size());
    };
    for (SectionId id : {SectionId::kParts, SectionId::kConnectivity, SectionId::kGeometry}) {
      const int rejected = qt::forged_sweep(rng, c.bytes, id, 300, check);
      EXPECT_GT(rejected, 100) << int(id);
    }
    for (size_t n = 0; n < c.bytes.size(); n += 1 + c.bytes.size() / 97)
      EXPECT_FALSE(decode(std::span(c.bytes.data(), n)).ok()) << n;
  }
}

namespace {

// A PartSink that writes the binary PLY of the parts into a string at their offsets, and
// checks what each part promises: ids in order, corners naming only vertices given so far.
struct PlyInMemory : PartSink {
  std::string bytes, header;
  StreamTotals totals;
  uint64_t vertices_seen = 0, faces_seen = 0;
  int parts = 0;
  bool begin(const StreamTotals& t) override {
    totals = t;
    header = io::ply_header(t.vertices, t.faces);
    bytes.assign(io::ply_face_offset(header.size(), t.vertices, t.faces, t.corners), '\0');
    bytes.replace(0, header.size(), header);
    return true;
  }
  bool part(const DecodedPart& d) override {
    EXPECT_EQ(d.index, uint32_t(parts));
    EXPECT_EQ(d.first_vertex, vertices_seen);
    EXPECT_EQ(d.first_face, faces_seen);
    vertices_seen += d.positions.size() / 3;
    for (uint32_t v : d.corners) EXPECT_LT(v, vertices_seen);
    std::string v, f;
    io::append_ply_vertices(d.positions, v);
    EXPECT_TRUE(io::append_ply_faces(d.face_offsets, d.corners, f));
    const uint64_t vo = io::ply_vertex_offset(header.size(), d.first_vertex);
    const uint64_t fo = io::ply_face_offset(header.size(), totals.vertices, d.first_face, d.first_corner);
    if (vo + v.size() > bytes.size() || fo + f.size() > bytes.size()) return false;
    bytes.replace(vo, v.size(), v);
    bytes.replace(fo, f.size(), f);
    faces_seen += d.face_offsets.empty() ? 0 : d.face_offsets.size() - 1;
    ++parts;
    return true;
  }
};

}  // namespace

// decode_parts(): the parts in order, each usable on its own; written at their offsets they
// make exactly write_ply(decode()). A stream without parts is one part; streams whose mesh
// needs the whole of it are refused, and forged ones end in an error, never a crash.
TEST(Parts, DecodePartByPartMakesTheSamePly) {
  std::mt19937 rng(12);
  const Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::torus_grid(60, 50), 0.02), 0.1));
  for (uint32_t part_faces : {0u, 300u}) {
    const Coded c = encode_parts(m, part_faces, 12);
    ASSERT_TRUE(decodes_in_parts(c.bytes));
    for (uint32_t threads : {1u, 3u}) {
      PlyInMemory sink;
      DecodeOptions o;
      o.threads = threads;
      auto s = decode_parts(c.bytes, sink, o);
      ASSERT_FALSE(s.has_value()) << s->message;
      EXPECT_EQ(sink.parts, part_faces ? int(c.report.parts) : 1);
      EXPECT_EQ(sink.bytes, io::write_ply(decode(c.bytes).value()));
    }
  }
  Mesh with_colors = m;
  with_colors.colors.assign(m.positions.size(), 0.5f);
  const Coded colored = encode_parts(with_colors, 300);
  EXPECT_FALSE(decodes_in_parts(colored.bytes));
  PlyInMemory refused;
  auto s = decode_parts(colored.bytes, refused);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->code, Error::kInvalidArgument);
  EXPECT_EQ(refused.parts, 0);
  // Forged parts: an error or parts that keep their promises (the sink's checks).
  const Coded c = encode_parts(m, 300, 12);
  int rejected = 0;
  auto container = read_container(c.bytes);
  ASSERT_TRUE(container.ok());
  std::vector<Section> sections = container.value().sections;
  for (int i = 0; i < 200; ++i) {
    const size_t k = rng() % sections.size();
    const std::vector<uint8_t> original(sections[k].bytes.begin(), sections[k].bytes.end());
    const std::vector<uint8_t> forged = qt::forge(rng, original, i);
    std::vector<Section> mutated = sections;
    mutated[k].bytes = forged;
    PlyInMemory sink;
    rejected += decode_parts(write_container(mutated, container.value().major, container.value().minor), sink).has_value();
  }
  EXPECT_GT(rejected, 100);
}

namespace {

// A PartSink that appends the parts into one mesh, checking their promises, and says when
// each part came (how many bytes had been fed by then).
struct IntoOneMesh : PartSink {
  Mesh mesh;
  StreamTotals totals;
  int begins = 0;
  std::vector<size_t> fed_at;  // per part
  size_t fed = 0;
  bool begin(const StreamTotals& t) override {
    totals = t, ++begins;
    return true;
  }
  bool part(const DecodedPart& d) override {
    EXPECT_EQ(d.index, uint32_t(fed_at.size()));
    EXPECT_EQ(d.first_vertex, mesh.vertex_count());
    EXPECT_EQ(d.first_face, mesh.face_count());
    mesh.positions.insert(mesh.positions.end(), d.positions.begin(), d.positions.end());
    for (size_t f = 0; f + 1 < d.face_offsets.size(); ++f) {
      std::vector<uint32_t> c(d.corners.begin() + d.face_offsets[f], d.corners.begin() + d.face_offsets[f + 1]);
      for (uint32_t v : c) EXPECT_LT(v, mesh.vertex_count());
      mesh.add_face(c);
    }
    fed_at.push_back(fed);
    return true;
  }
};

// Feeds `bytes` in pieces of `piece` bytes (the last shorter), then finishes.
std::optional<Status> feed_in_pieces(StreamDecoder& d, IntoOneMesh& sink, std::span<const uint8_t> bytes, size_t piece) {
  for (size_t at = 0; at < bytes.size(); at += piece) {
    const size_t n = std::min(piece, bytes.size() - at);
    sink.fed = at + n;
    if (auto e = d.feed(bytes.subspan(at, n))) return e;
  }
  return d.finish();
}

}  // namespace

// StreamDecoder (decode_parts() while the bytes arrive): fed in pieces of any size, it gives
// decode()'s mesh, each part as soon as its sections are here (long before the last byte),
// with the part count alone announced first; a stream not in parts comes as one part at the
// end with its totals.
TEST(Parts, StreamDecoderHandsOutPartsAsTheirBytesArrive) {
  std::mt19937 rng(21);
  const Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::delete_faces(rng, qt::torus_grid(60, 50), 0.02), 0.1));
  const Coded c = encode_parts(m, 300, 12);
  ASSERT_GT(c.report.parts, 4u);
  const Mesh whole = decode(c.bytes).value();
  for (size_t piece : {size_t{1}, size_t{7}, size_t{1000}, c.bytes.size()}) {
    for (uint32_t threads : {1u, 2u}) {
      SCOPED_TRACE(piece);
      SCOPED_TRACE(threads);
      IntoOneMesh sink;
      DecodeOptions o;
      o.threads = threads;
      StreamDecoder d(sink, o);
      auto e = feed_in_pieces(d, sink, c.bytes, piece);
      ASSERT_FALSE(e.has_value()) << e->message;
      EXPECT_EQ(sink.begins, 1);
      EXPECT_FALSE(sink.totals.complete);
      EXPECT_EQ(sink.totals.parts, c.report.parts);
      EXPECT_EQ(d.part_count(), c.report.parts);
      EXPECT_EQ(d.parts_done(), c.report.parts);
      EXPECT_EQ(sink.mesh.positions, whole.positions);
      EXPECT_EQ(sink.mesh.face_indices, whole.face_indices);
      EXPECT_EQ(sink.mesh.face_offsets, whole.face_offsets);
      ASSERT_EQ(sink.fed_at.size(), c.report.parts);
      // Every part but the last few (a part per thread decodes at once) is out before the
      // stream's last byte is in.
      if (piece < 1000) EXPECT_LT(sink.fed_at[c.report.parts - 1 - threads], c.bytes.size());
      if (piece < 1000) EXPECT_LT(sink.fed_at[0], c.bytes.size() / 2);
    }
  }
  const Coded one = encode_parts(m, 0, 12);
  IntoOneMesh sink;
  StreamDecoder d(sink);
  ASSERT_FALSE(feed_in_pieces(d, sink, one.bytes, 100).has_value());
  EXPECT_TRUE(sink.totals.complete);
  EXPECT_EQ(sink.totals.vertices, m.vertex_count());
  EXPECT_EQ(sink.fed_at, std::vector<size_t>{one.bytes.size()});
  EXPECT_EQ(sink.mesh.face_indices, decode(one.bytes).value().face_indices);
}

// Hostile or cut streams fed in pieces end in an Error exactly when decode_parts() of the
// whole gives one (the checksum at finish(), the sections as they come), never a crash;
// what was handed out before keeps its promises (the sink's checks). A stream that needs
// the whole mesh is refused by name; after an Error every call repeats it.
TEST(Parts, StreamDecoderRefusesWhatDecodePartsRefuses) {
  std::mt19937 rng(22);
  const Mesh m = qt::relabel(rng, qt::split_quads(rng, qt::torus_grid(40, 30), 0.1));
  const Coded c = encode_parts(m, 200, 12);
  ASSERT_GT(c.report.parts, 2u);
  for (size_t n : {size_t{0}, size_t{3}, size_t{19}, size_t{40}, c.bytes.size() / 2, c.bytes.size() - 1}) {
    IntoOneMesh sink;
    StreamDecoder d(sink);
    auto e = feed_in_pieces(d, sink, std::span(c.bytes.data(), n), 13);
    ASSERT_TRUE(e.has_value()) << n;
    EXPECT_TRUE(e->code == Error::kTruncated || e->code == Error::kBadMagic) << n << ": " << e->message;
    EXPECT_EQ(d.finish().value().message, e->message);
  }
  std::vector<uint8_t> longer = c.bytes;
  longer.push_back(0);
  {
    IntoOneMesh sink;
    StreamDecoder d(sink);
    auto e = feed_in_pieces(d, sink, longer, 64);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code, Error::kCorrupt);
    EXPECT_EQ(d.feed(std::span(c.bytes.data(), 4)).value().message, e->message);
  }
  int rejected = 0;
  for (int i = 0; i < 300; ++i) {
    std::vector<uint8_t> forged = qt::forge(rng, c.bytes, i);
    if (i % 3 == 0) {  // a forged section with a valid checksum: decoded as far as it goes
      auto container = read_container(c.bytes);
      std::vector<Section> sections = container.value().sections;
      const size_t k = rng() % sections.size();
      const std::vector<uint8_t> t = qt::forge(rng, std::vector<uint8_t>(sections[k].bytes.begin(), sections[k].bytes.end()), i / 3);
      sections[k].bytes = t;
      forged = write_container(sections, container.value().major, container.value().minor);
    }
    PlyInMemory whole_sink;
    const bool whole_ok = !decode_parts(forged, whole_sink).has_value();
    IntoOneMesh sink;
    StreamDecoder d(sink);
    const bool streamed_ok = !feed_in_pieces(d, sink, forged, 1 + rng() % 300).has_value();
    EXPECT_EQ(whole_ok, streamed_ok) << i;
    rejected += !streamed_ok;
    if (whole_ok && streamed_ok) EXPECT_EQ(sink.mesh.face_indices, decode(forged).value().face_indices) << i;
  }
  EXPECT_GT(rejected, 150);
  Mesh with_colors = m;
  with_colors.colors.assign(m.positions.size(), 0.5f);
  const Coded colored = encode_parts(with_colors, 200);
  IntoOneMesh sink;
  StreamDecoder d(sink);
  auto e = feed_in_pieces(d, sink, colored.bytes, 256);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code, Error::kInvalidArgument) << e->message;
  EXPECT_NE(e->message.find("decode()"), std::string::npos);
}
