// Fuzz target: encode-decode round trip with exact comparison, on a mesh built from the input:
// byte 0 picks the builder (a polygon soup, which the encoder mostly refuses, or a voxel
// surface grown from the input's bits with faces deleted and quads split into triangles by
// later bits, which is always a manifold, or a planar triangulation for --method delaunay2d:
// a jittered grid with holes and random flips). Every format (8 with and without residual
// tables), delaunay2d and a quantized variant must round-trip or be refused cleanly, and so
// must the mesh fed part by part (PartEncoder).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>

#include "quadzip/io.h"
#include "planar_meshes.h"
#include "random_meshes.h"

using namespace quadzip;

namespace {

// Faces of degree 3..5 over a few vertices: the encoder refuses most, must never crash.
Mesh soup(const uint8_t* d, size_t n) {
  const uint32_t nv = n ? 4 + d[0] % 60 : 4;
  Mesh m = gen::make_mesh(nv, {});
  for (size_t i = 1; i < n;) {
    const uint32_t k = 3 + d[i++] % 3;
    if (i + k > n) break;
    std::vector<uint32_t> f(k);
    for (uint32_t j = 0; j < k; ++j) f[j] = d[i++] % nv;
    m.add_face(f);
  }
  return m;
}

// Per-corner texture coordinates from the input bits: seams, corners without one, unused entries.
void add_texcoords(Mesh& m, std::mt19937& rng) {
  std::vector<uint32_t> last(m.vertex_count(), kNoAttribute);
  for (size_t c = 0; c < m.face_indices.size(); ++c) {
    const uint32_t r = rng() % 8, v = m.face_indices[c];
    uint32_t e = last[v];
    if (r == 0) e = kNoAttribute;
    else if (e == kNoAttribute || r == 1) e = uint32_t(m.texcoords.size() / 2), m.texcoords.insert(m.texcoords.end(), {float(rng() % 97) / 8, float(rng() % 89) / 4});
    else if (r == 2 && !m.texcoords.empty()) e = uint32_t(rng() % (m.texcoords.size() / 2));
    if (e != kNoAttribute) last[v] = e;
    m.texcoord_indices.push_back(e);
  }
  m.texcoords.insert(m.texcoords.end(), {0.5f, 0.25f});
}

// Face tags in runs and a material library (the OBJ metadata section).
void add_tags(Mesh& m, std::mt19937& rng) {
  const uint32_t tags = 1 + rng() % 5;
  for (uint32_t t = 0; t < tags; ++t) m.face_tags.push_back({"o" + std::to_string(t % 2), "", "m" + std::to_string(t), ""});
  uint32_t current = 0;
  for (size_t f = 0; f < m.face_count(); ++f) {
    if (rng() % 5 == 0) current = uint32_t(rng() % tags);
    m.face_tag_indices.push_back(current);
  }
  m.material_libraries = {"x.mtl"};
}

// Messy input for the repair section: some faces turned, duplicated, or repeating a vertex.
Mesh make_messy(const Mesh& m, std::mt19937& rng) {
  Mesh out;
  out.positions = m.positions;
  for (size_t f = 0; f < m.face_count(); ++f) {
    std::vector<uint32_t> c(m.face(f).begin(), m.face(f).end());
    const uint32_t r = rng() % 12;
    if (r == 0) std::reverse(c.begin(), c.end());
    out.add_face(c);
    if (r == 1) out.add_face(c);
    if (r == 2) c[1] = c[0], out.add_face(c);
  }
  return out;
}

Mesh voxels(const uint8_t* d, size_t n) {
  std::seed_seq seq(d, d + n);
  std::mt19937 rng(seq);
  const uint32_t box = n ? 3 + d[0] % 3 : 3;
  Mesh m = gen::random_voxels(rng, box, 0.2 + 0.6 * (n > 1 ? d[1] / 255.0 : 0.5));
  if (n > 2 && d[2] & 1) m = gen::delete_faces(rng, m, (d[2] >> 1) / 400.0);
  if (n > 3 && d[3] & 1) m = gen::split_quads(rng, m, (d[3] >> 1) / 127.0);
  m = gen::relabel(rng, m);
  if (n > 4 && d[4] & 4) m = make_messy(m, rng);
  if (n > 4 && d[4] & 1) add_texcoords(m, rng);
  if (n > 4 && d[4] & 2 && m.face_count()) add_tags(m, rng);
  if (n > 4 && d[4] & 8)
    for (size_t i = 0; i < m.positions.size(); ++i) m.colors.push_back(d[4] & 16 ? float(rng() % 256) : float(rng() % 1000) / 999);
  return m;
}

// A valid planar triangulation (grid cells removed by input bits, random flips), or, with a
// byte's low bit set, the same mesh with a few vertices moved by the input (mostly refused).
Mesh planar_mesh(const uint8_t* d, size_t n) {
  std::seed_seq seq(d, d + n);
  std::mt19937 rng(seq);
  const int k = n ? 2 + d[0] % 14 : 4;
  gen2d::Planar m = gen2d::grid(rng, k, 64, n > 1 ? d[1] % 16 : 0, true, [&](int x, int y) {
    const size_t bit = size_t(y * k + x);
    return !(n > 2 + bit / 8 && bit > 0 && ((d[2 + bit / 8] >> (bit % 8)) & 1) && (bit % 5 == 0));
  });
  gen2d::random_flips(rng, m, n > 2 ? d[2] % 64 : 0);
  if (n > 3 && (d[3] & 1))
    for (size_t i = 4; i + 2 < n && i < 40; i += 3) m.pts[d[i] % m.pts.size()] = {d[i + 1] * 4, d[i + 2] * 4};
  return gen2d::to_mesh(rng, m, n > 1 && (d[1] & 16), gen2d::Coords::kIntegers, n > 2 ? d[2] % 3 : 0);
}

// part_faces: 0 whole; else parts of that many faces (one thread: the stream is the same for
// every count, and starting threads under the sanitizers costs more than the coding).
void check(const Mesh& m, uint32_t format, uint32_t bits, Method method = Method::kPolygon,
           ResidualCoding residuals = ResidualCoding::kAuto, uint32_t part_faces = 0) {
  EncodeOptions opt;
  opt.part_faces = part_faces;
  opt.method = method;
  opt.residual_coding = residuals;
  opt.allow_fallback = (bits & 1) != 0;
  opt.format = format;
  opt.quantization_bits = bits;
  EncodeReport rep;
  auto enc = encode(m, opt, &rep);
  if (!enc.ok()) {
    if (enc.status().message.empty()) std::abort();
    return;
  }
  auto dec = decode(enc.value());
  if (!dec.ok()) std::abort();
  float extent = 0;
  for (float x : m.positions) extent = std::max(extent, std::fabs(x));
  const double tol = bits ? rep.max_error + 2 * double(extent) * 0x1p-24 : 0;
  if (io::compare_roundtrip(m, dec.value(), rep, tol)) std::abort();
}

// Fed part by part (quadzip::PartEncoder) in runs of `run` faces: its positions and faces only
// (the encoder takes nothing else), lossless; an exact round trip or a clean refusal (a messy
// part, a symmetric mesh, fewer than two parts).
void check_part_by_part(const Mesh& input, uint32_t run) {
  Mesh m;
  m.positions = input.positions, m.face_offsets = input.face_offsets, m.face_indices = input.face_indices;
  PartEncoder pe(m.positions, EncodeOptions{}, true);
  std::optional<Status> refused;
  for (size_t first = 0; first < m.face_count() && !refused; first += run) {
    const size_t last = std::min<size_t>(m.face_count(), first + run);
    std::vector<uint32_t> offsets;
    for (size_t f = first; f <= last; ++f) offsets.push_back(m.face_offsets[f] - m.face_offsets[first]);
    refused = pe.add(offsets, std::span<const uint32_t>(m.face_indices.data() + m.face_offsets[first], offsets.back()));
  }
  EncodeReport rep;
  auto enc = refused ? Result<std::vector<uint8_t>>(*refused) : pe.finish(&rep);
  if (!enc.ok()) {
    if (enc.status().message.empty()) std::abort();
    return;
  }
  auto dec = decode(enc.value());
  if (!dec.ok() || io::compare_roundtrip(m, dec.value(), rep, 0)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  if ((data[0] & 3) == 2) {
    const Mesh m = planar_mesh(data + 1, size - 1);
    check(m, kFormatMajor, 0, Method::kDelaunay2D);
    check(m, kFormatMajor, 1 + data[0] % 28, Method::kDelaunay2D);
    check(m, kFormatMajor, 0);
    return 0;
  }
  const Mesh m = data[0] & 1 ? voxels(data + 1, size - 1) : soup(data + 1, size - 1);
  check(m, kThesisFormat, 0);  // refuses polygons and messy input cleanly
  // Two-way targets, pivot residuals, bypass bits; voxels are mirror-symmetric. The default
  // takes the two-way residual pass at every size in fuzzing builds.
  check(m, kFormatMajor, 0);
  check(m, kFormatMajor, 1 + data[0] % 30);
  check(m, kFormatMajor, 0, Method::kPolygon, ResidualCoding::kAdaptive);
  check(m, kFormatMajor, 1 + (data[0] >> 2) % 30, Method::kPolygon, ResidualCoding::kAdaptive);
  check(m, kFormatMajor, 0, Method::kPolygon, ResidualCoding::kTables);  // table residuals (rANS)
  check(m, kFormatMajor, 1 + (data[0] >> 3) % 30, Method::kPolygon, ResidualCoding::kTables);
  check(m, kFormatMajor, 0, Method::kDelaunay2D);  // almost always refused as not planar
  // In parts of a few faces: pinched borders, copies of copies, repaired pieces in parts
  // (lossless or quantized by one input bit, so that the replay stays quick).
  check(m, kFormatMajor, (data[0] & 4) ? 1 + (data[0] >> 3) % 30 : 0, Method::kPolygon, ResidualCoding::kAuto,
        3 + (data[0] >> 2) % 61);
  check_part_by_part(m, 2 + (data[0] >> 2) % 17);
  return 0;
}
