// DELAUNAY2D encoder and decoder. The encoder checks the mesh (section 7 of the design note),
// maps x, y to the integer grid every predicate runs on, orders the vertices (border loops,
// interior in Hilbert order, unreferenced last), runs Lawson's flips on the mesh, checks that
// they end in the decoder's own CDT, and codes the flips in rounds by running the decoder's
// round loop with an oracle. The decoder is the same code without the oracle.
#include "planar/planar_codec.h"

#include <algorithm>
#include <array>
#include <limits>
#include <tuple>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <unordered_map>

#include "core/byte_io.h"
#include "core/status.h"
#include "core/twins.h"
#include "entropy/coder_io.h"
#include "core/float_grid.h"
#include "entropy/class_tree_residuals.h"
#include "planar/cdt.h"
#include "planar/flip_rounds.h"

namespace quadzip::planar {

namespace {

using entropy::DecodeIo;
using entropy::EncodeIo;

constexpr uint8_t kFlagClockwise = 1, kFlagIndexRule = 2, kFlagHasZ = 4, kFlagLinear = 32, kFlagLoose = 64;
constexpr int64_t kGridLimit = int64_t{1} << kCoordBits;
constexpr int64_t kZLimit = int64_t{1} << 40;

inline uint64_t flip_cap(uint64_t m) { return 16 * m + 1024; }

std::string vtx(uint32_t v) { return std::to_string(uint64_t{v} + 1); }

// ---- the integer grid ------------------------------------------------------------------------

struct GridMap {
  Grid kind = Grid::kQuantized;
  uint32_t bits = 0, decimals = 0;
  int32_t exponent = 0;             // binary: x = X * 2^exponent
  int64_t ox = 0, oy = 0, oz = 0;   // integer offsets (decimal, binary); quantized: 0
  float x0 = 0, y0 = 0, z0 = 0, step = 1;  // quantized

  float to_float_xy(int64_t v, int axis) const {
    switch (kind) {
      case Grid::kDecimal: return core::decimal_to_float(v + (axis ? oy : ox), decimals);
      case Grid::kBinary: return float(std::ldexp(double(v + (axis ? oy : ox)), exponent));
      case Grid::kQuantized: break;
    }
    return float(double(axis ? y0 : x0) + double(v) * double(step));
  }
  float to_float_z(int64_t v, bool quantized) const {
    return quantized ? float(double(z0) + double(v) * double(step)) : core::unord(uint32_t(v));
  }
};

// The exponent of the lowest set bit of a finite float (x = odd * 2^e), or INT_MAX for 0.
int lowest_bit_exponent(float x) {
  if (x == 0) return std::numeric_limits<int>::max();
  int e = 0;
  const double f = std::frexp(double(x), &e);  // x = f * 2^e, 0.5 <= |f| < 1
  int64_t mant = std::llround(std::ldexp(f, 53));
  e -= 53;
  while ((mant & 1) == 0) mant >>= 1, ++e;
  return e;
}

// Lossless: the first of decimal grids d = 0..9 and the binary grid on which every x and y
// sits exactly with a span below 2^28. Fills X, Y.
bool lossless_grid(const Mesh& mesh, GridMap& g, std::vector<Point>& xy, std::string& why) {
  const size_t n = mesh.vertex_count();
  const float* p = mesh.positions.data();
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[3 * i]) || !std::isfinite(p[3 * i + 1])) {
      why = "vertex " + vtx(uint32_t(i)) + " has a non-finite x or y";
      return false;
    }
  const auto span_ok = [&](auto&& to_int) {
    int64_t lo[2] = {INT64_MAX, INT64_MAX}, hi[2] = {INT64_MIN, INT64_MIN};
    for (size_t i = 0; i < n; ++i)
      for (int a = 0; a < 2; ++a) {
        const int64_t v = to_int(p[3 * i + a]);
        lo[a] = std::min(lo[a], v), hi[a] = std::max(hi[a], v);
      }
    if (n && (hi[0] - lo[0] >= kGridLimit || hi[1] - lo[1] >= kGridLimit)) return false;
    g.ox = n ? lo[0] : 0, g.oy = n ? lo[1] : 0;
    xy.resize(n);
    for (size_t i = 0; i < n; ++i) xy[i] = {to_int(p[3 * i]) - g.ox, to_int(p[3 * i + 1]) - g.oy};
    return true;
  };
  for (uint32_t d = 0; d <= core::kMaxDecimals; ++d) {
    bool all = true;
    for (size_t i = 0; i < n && all; ++i) all = core::on_grid(p[3 * i], d) && core::on_grid(p[3 * i + 1], d);
    if (!all) continue;
    g.kind = Grid::kDecimal, g.decimals = d;
    if (span_ok([d](float x) { return core::decimal_of(x, d); })) return true;
    break;  // a finer grid only spans more
  }
  int e = std::numeric_limits<int>::max();
  for (size_t i = 0; i < n; ++i) e = std::min({e, lowest_bit_exponent(p[3 * i]), lowest_bit_exponent(p[3 * i + 1])});
  if (e == std::numeric_limits<int>::max()) e = 0;
  bool fits = true;
  for (size_t i = 0; i < n && fits; ++i)
    for (int a = 0; a < 2; ++a) fits = fits && std::fabs(std::ldexp(double(p[3 * i + a]), -e)) < 0x1p62;
  if (fits) {
    g.kind = Grid::kBinary, g.exponent = e;
    if (span_ok([e](float x) { return int64_t(std::ldexp(double(x), -e)); })) return true;
  }
  why = "x and y are not on a decimal or binary grid spanning at most 2^28 steps (use -q BITS, at most 28)";
  return false;
}

bool quantized_grid(const Mesh& mesh, uint32_t bits, GridMap& g, std::vector<Point>& xy, std::string& why) {
  const size_t n = mesh.vertex_count();
  const float* p = mesh.positions.data();
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      const float v = p[3 * i + a];
      if (!std::isfinite(v)) {
        why = "vertex " + vtx(uint32_t(i)) + " has a non-finite coordinate";
        return false;
      }
      if (i == 0 || v < lo[a]) lo[a] = v;
      if (i == 0 || v > hi[a]) hi[a] = v;
    }
  const double extent = std::max(double(hi[0]) - lo[0], double(hi[1]) - lo[1]);
  const double levels = double((uint64_t{1} << bits) - 1);
  g.kind = Grid::kQuantized, g.bits = bits;
  g.x0 = lo[0], g.y0 = lo[1], g.z0 = lo[2];
  g.step = extent > 0 ? float(extent / levels) : 1.0f;
  if (!(g.step > 0) || !std::isfinite(g.step)) g.step = 1.0f;
  xy.resize(n);
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 2; ++a) {
      const double q = std::nearbyint((double(p[3 * i + a]) - (a ? g.y0 : g.x0)) / double(g.step));
      (a ? xy[i].y : xy[i].x) = std::clamp<int64_t>(int64_t(q), 0, int64_t(levels));
    }
  return true;
}

// ---- mesh checks and border loops -----------------------------------------------------------

struct Prepared {
  std::vector<uint32_t> tris;     // CCW, input numbering, 3 per face
  bool clockwise = false;
  std::vector<uint32_t> loop_sizes;
  std::vector<uint32_t> order;    // stream order -> input vertex
  uint32_t triangulated = 0;      // vertices in loops or interior
};

Status refuse(Error code, std::string what, int64_t face = -1) {
  Status s = make_error(code, std::move(what));
  s.face = face;
  return s;
}

Result<Prepared> prepare(const Mesh& mesh, const std::vector<Point>& xy) {
  const uint32_t n = uint32_t(mesh.vertex_count());
  const uint32_t nf = uint32_t(mesh.face_count());
  Prepared out;
  out.tris.resize(3ull * nf);
  std::vector<uint8_t> referenced(n, 0);
  int64_t first_ccw = -1, first_cw = -1;
  uint32_t ccw = 0;
  for (uint32_t f = 0; f < nf; ++f) {
    const auto c = mesh.face(f);
    if (c.size() != 3)
      return refuse(Error::kNotPlanar, "face " + vtx(f) + " has " + std::to_string(c.size()) +
                                           " corners; --method delaunay2d codes triangle meshes only", f);
    for (uint32_t v : c)
      if (v >= n) return refuse(Error::kBadIndex, "face " + vtx(f) + " references vertex " + vtx(v) + ", which does not exist", f);
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2])
      return refuse(Error::kDegenerateFace, "face " + vtx(f) + " repeats a vertex", f);
    const int64_t s = orient(xy[c[0]], xy[c[1]], xy[c[2]]);
    if (s == 0)
      return refuse(Error::kNotPlanar, "face " + vtx(f) + " has zero area in x,y (collinear or vertical)", f);
    if (s > 0) {
      ++ccw;
      if (first_ccw < 0) first_ccw = f;
    } else if (first_cw < 0) {
      first_cw = f;
    }
    for (int j = 0; j < 3; ++j) out.tris[3 * f + j] = c[j], referenced[c[j]] = 1;
  }
  if (ccw && ccw != nf) {
    const bool minority_cw = ccw * 2 >= nf;
    const int64_t f = minority_cw ? first_cw : first_ccw;
    return refuse(Error::kNotPlanar,
                  "mixed face orientation in x,y: face " + vtx(uint32_t(f)) + " is " +
                      (minority_cw ? "clockwise" : "counter-clockwise") + ", " + std::to_string(minority_cw ? ccw : nf - ccw) +
                      " of " + std::to_string(nf) + " faces are not (a fold, an overhang or a flipped face)",
                  f);
  }
  out.clockwise = nf && ccw == 0;
  if (out.clockwise)
    for (uint32_t f = 0; f < nf; ++f) std::swap(out.tris[3 * f + 1], out.tris[3 * f + 2]);

  // Duplicate (x,y) among the triangulated vertices.
  {
    std::vector<uint32_t> idx;
    for (uint32_t v = 0; v < n; ++v)
      if (referenced[v]) idx.push_back(v);
    std::sort(idx.begin(), idx.end(), [&](uint32_t a, uint32_t b) {
      return xy[a].x != xy[b].x ? xy[a].x < xy[b].x : xy[a].y != xy[b].y ? xy[a].y < xy[b].y : a < b;
    });
    for (size_t i = 1; i < idx.size(); ++i)
      if (xy[idx[i]] == xy[idx[i - 1]])
        return refuse(Error::kNotPlanar, "duplicate (x,y) point: vertices " + vtx(idx[i - 1]) + " and " + vtx(idx[i]) +
                                             " (on the coding grid)");
  }

  // Directed edges: half-edge h = corner h's vertex -> the next corner's vertex.
  const uint32_t nh = 3 * nf;
  const auto from = [&](uint32_t h) { return out.tris[h]; };
  const auto to = [&](uint32_t h) { return out.tris[next_corner(h)]; };
  core::Twins twins = core::match_twins(nh, from, to);
  if (twins.repeated_a != core::kNoTwin) {
    const uint32_t h = twins.repeated_a, g = twins.repeated_b;
    const uint32_t a = std::min(h, g) / 3, b = std::max(h, g) / 3;
    return refuse(Error::kNonManifoldEdge,
                  "edge (" + vtx(from(h)) + ", " + vtx(to(h)) + ") is used twice in the same direction, by faces " +
                      vtx(a) + " and " + vtx(b) + " (a duplicate face, or more than two faces on the edge)",
                  b);
  }
  const std::vector<uint32_t>& twin = twins.twin;
  // One boundary pass and one fan per vertex.
  std::vector<uint32_t> border_next(n, kNoCorner), corners(n, 0), start(n, kNoCorner);
  for (uint32_t h = 0; h < nh; ++h) {
    ++corners[from(h)];
    if (twin[h] != kNoCorner) continue;
    if (border_next[from(h)] != kNoCorner)
      return refuse(Error::kNonManifoldVertex, "vertex " + vtx(from(h)) + " lies on the border twice (non-manifold vertex)", h / 3);
    border_next[from(h)] = to(h);
    start[from(h)] = h;
  }
  {
    std::vector<uint32_t> seen(n, 0);
    for (uint32_t h = 0; h < nh; ++h) {
      const uint32_t v = from(h);
      if (seen[v]) continue;
      // Walk v's fan: corner k -> the corner at v across the edge entering k (clockwise), from
      // the border corner if there is one.
      uint32_t k = start[v] != kNoCorner ? start[v] : h, count = 0;
      const uint32_t first = k;
      do {
        ++count;
        const uint32_t in = prev_corner(k);  // half-edge entering v
        if (twin[in] == kNoCorner) break;
        k = twin[in];                          // leaves v in the neighbouring face
      } while (k != first && count <= corners[v]);
      if (count != corners[v])
        return refuse(Error::kNonManifoldVertex,
                      "vertex " + vtx(v) + " is non-manifold: its faces form several fans", h / 3);
      seen[v] = 1;
    }
  }
  // Border loops, each from its smallest vertex; loops by their smallest vertex.
  std::vector<uint8_t> placed(n, 0);
  for (uint32_t v = 0; v < n; ++v) {
    if (border_next[v] == kNoCorner || placed[v]) continue;
    uint32_t k = 0, u = v;
    do {
      if (placed[u] || border_next[u] == kNoCorner)
        return refuse(Error::kNonManifoldVertex, "the border through vertex " + vtx(u) + " does not close");
      placed[u] = 1;
      out.order.push_back(u);
      u = border_next[u];
      ++k;
    } while (u != v);
    if (k < 3) return refuse(Error::kNotPlanar, "border loop through vertex " + vtx(v) + " has fewer than 3 edges");
    out.loop_sizes.push_back(k);
  }
  std::vector<uint32_t> interior;
  for (uint32_t v = 0; v < n; ++v)
    if (referenced[v] && !placed[v]) interior.push_back(v);
  for (uint32_t v : hilbert_order(xy, interior)) out.order.push_back(v);
  out.triangulated = uint32_t(out.order.size());
  for (uint32_t v = 0; v < n; ++v)
    if (!referenced[v]) out.order.push_back(v);
  if (nf && out.loop_sizes.empty()) return refuse(Error::kNotPlanar, "the mesh has no border (a closed surface is not planar)");
  return out;
}

// Triangles as rotation-normalised triples (smallest vertex first), sorted.
std::vector<std::array<uint32_t, 3>> triangle_set(const std::vector<uint32_t>& v) {
  std::vector<std::array<uint32_t, 3>> s(v.size() / 3);
  for (size_t t = 0; t < s.size(); ++t) {
    uint32_t a = v[3 * t], b = v[3 * t + 1], c = v[3 * t + 2];
    while (a > b || a > c) std::tie(a, b, c) = std::make_tuple(b, c, a);
    s[t] = {a, b, c};
  }
  std::sort(s.begin(), s.end());
  return s;
}

std::array<uint32_t, 3> sorted_key(uint32_t a, uint32_t b, uint32_t c) {
  std::array<uint32_t, 3> k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// ---- positions -----------------------------------------------------------------------------

// Each vertex predicted from the one before it in stream order (`linear`: extrapolated from the
// two before it, which makes the constant steps of regular grids cost nothing).
template <class Io>
bool code_positions(Io& io, std::vector<int64_t>& v, uint64_t n, bool quantized_z, bool linear) {
  auto models = std::make_unique<entropy::ResidualModels>();
  int64_t prev[3] = {0, 0, 0}, step[3] = {0, 0, 0};
  if constexpr (!Io::kEncoding) v.clear(), v.reserve(3 * std::min<uint64_t>(n, 1u << 20));
  for (uint64_t i = 0; i < n; ++i) {
    if constexpr (!Io::kEncoding)
      if ((i & 1023) == 0 && io.rc.overrun() > 8) return false;
    int64_t e[3] = {0, 0, 0}, pred[3];
    for (int a = 0; a < 3; ++a) pred[a] = prev[a] + (linear ? step[a] : 0);  // |pred| < 2^42
    if constexpr (Io::kEncoding)
      for (int a = 0; a < 3; ++a) e[a] = v[3 * i + a] - pred[a];
    if (!entropy::code_residual(io, *models, e)) return false;
    for (int a = 0; a < 3; ++a) {
      const int64_t x = pred[a] + e[a];  // |e| < 2^62: no overflow
      const bool ok = a < 2 ? (x >= 0 && x < kGridLimit)
                            : (quantized_z ? (x > -kZLimit && x < kZLimit) : (x >= 0 && x <= 0xffffffffll));
      if (!ok) return false;
      step[a] = x - prev[a];
      prev[a] = x;
      if constexpr (!Io::kEncoding) v.push_back(x);
    }
  }
  return true;
}

}  // namespace

Result<std::vector<uint8_t>> encode_planar(const Mesh& mesh, uint32_t bits, PlanarReport* report,
                                           std::vector<float>* decoded_positions) {
  if (bits > uint32_t(kCoordBits))
    return make_error(Error::kInvalidArgument, "--method delaunay2d quantizes x,y to at most 28 bits");
  const size_t n64 = mesh.vertex_count();
  if (n64 >= (size_t{1} << 31)) return make_error(Error::kTooLarge, "too many vertices");
  const uint32_t n = uint32_t(n64);
  GridMap g;
  std::vector<Point> xy;
  std::string why;
  if (!(bits ? quantized_grid(mesh, bits, g, xy, why) : lossless_grid(mesh, g, xy, why)))
    return make_error(Error::kTooLarge, why);
  auto prepared = prepare(mesh, xy);
  if (!prepared.ok()) {
    if (!bits) return prepared.status();
    Status s = prepared.status();  // quantization can merge, flatten or fold what was valid
    s.message = "after quantizing x,y to " + std::to_string(bits) + " bits: " + s.message + "; try more bits";
    return s;
  }
  Prepared& prep = prepared.value();
  const uint32_t m = prep.triangulated;

  // z: one value for all, or per vertex (order-preserving float bits, or the x,y step).
  const float* pos = mesh.positions.data();
  bool has_z = false;
  for (uint32_t i = 1; i < n && !has_z; ++i) has_z = core::float_bits(pos[3 * i + 2]) != core::float_bits(pos[2]);

  // Positions: interior vertices in Hilbert order or row by row (regular grids), each with the
  // previous-vertex or the linear predictor; the smallest of the four is kept. The decoder
  // needs neither choice but the predictor bit: it reads vertices in stream order.
  const auto position_values = [&](const std::vector<uint32_t>& order, std::vector<int64_t>& values) -> bool {
    values.assign(3ull * n, 0);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t s = order[i];
      values[3 * i] = xy[s].x, values[3 * i + 1] = xy[s].y;
      if (!has_z) continue;
      if (bits) {
        const double q = std::nearbyint((double(pos[3 * s + 2]) - g.z0) / double(g.step));
        if (!(std::fabs(q) < double(kZLimit))) return false;
        values[3 * i + 2] = int64_t(q);
      } else {
        values[3 * i + 2] = core::ord(pos[3 * s + 2]);
      }
    }
    return true;
  };
  std::vector<uint8_t> geo_bytes;
  bool linear = false;
  {
    std::vector<uint32_t> rows = prep.order;
    const size_t loop_end = std::accumulate(prep.loop_sizes.begin(), prep.loop_sizes.end(), size_t{0});
    std::sort(rows.begin() + loop_end, rows.begin() + m, [&](uint32_t a, uint32_t b) {
      return xy[a].y != xy[b].y ? xy[a].y < xy[b].y : xy[a].x < xy[b].x;
    });
    const std::vector<uint32_t>* best_order = nullptr;
    std::vector<int64_t> values;
    for (const std::vector<uint32_t>* order : {&prep.order, &rows}) {
      if (!position_values(*order, values)) return make_error(Error::kTooLarge, "z spans too many quantization steps");
      for (bool lin : {false, true}) {
        EncodeIo io;
        code_positions(io, values, n, bits != 0, lin);
        std::vector<uint8_t> bytes = io.rc.finish();
        if (!best_order || bytes.size() < geo_bytes.size()) geo_bytes = std::move(bytes), linear = lin, best_order = order;
      }
    }
    if (best_order != &prep.order) prep.order = *best_order;
  }

  // Stream numbering.
  std::vector<uint32_t> rank(n);
  for (uint32_t i = 0; i < n; ++i) rank[prep.order[i]] = i;
  std::vector<Point> p(m);
  for (uint32_t i = 0; i < m; ++i) p[i] = xy[prep.order[i]];
  std::vector<uint32_t> tris(prep.tris.size());
  for (size_t c = 0; c < tris.size(); ++c) tris[c] = rank[prep.tris[c]];

  // Lawson from the mesh to the CDT, recording each flip ab -> cd.
  TriTable mesh_table = make_tri_table(tris, m);
  std::vector<std::array<uint32_t, 2>> flips;  // the new edge cd of each flip ab -> cd
  if (!lawson(mesh_table, p, flip_cap(m), [&](uint32_t, uint32_t, uint32_t c, uint32_t d) {
        flips.push_back({c, d});
      }))
    return make_error(Error::kTooLarge, "the mesh needs more than " + std::to_string(flip_cap(m)) +
                                            " flips to its Delaunay triangulation (the format's cap)");
  auto cdt = build_cdt(p, prep.loop_sizes, cdt_work_limit(m));
  if (!cdt.ok()) {
    if (cdt.status().message.find("more work") != std::string::npos) return make_error(Error::kTooLarge, cdt.status().message);
    return make_error(Error::kNotPlanar, "the mesh is not a planar triangulation of its vertices (it overlaps itself "
                                         "or a vertex lies in a foreign face): " + cdt.status().message +
                                         " (stream vertex numbers)");
  }
  TriTable& c = cdt.value();
  if (triangle_set(c.v) != triangle_set(mesh_table.v))
    return make_error(Error::kNotPlanar, "the mesh is not a planar triangulation of its vertices: it overlaps or "
                                         "folds over itself");

  // Decoder order = reverse Lawson, in ASAP levels of the triangle DAG: replayed on a copy
  // of the CDT, each triangle slot remembering the level of the flip that made it (a flip
  // reuses its two slots for the two triangles it creates).
  std::unordered_map<uint64_t, uint32_t> level_of_edge;
  level_of_edge.reserve(flips.size());
  {
    TriTable replay = c;
    std::vector<uint32_t> level(replay.triangle_count(), 0);
    for (size_t i = flips.size(); i-- > 0;) {
      const uint32_t cc = flips[i][0], d = flips[i][1];  // the decoder flips cd back
      const uint32_t x = replay.edge_corner(cc, d);
      if (x == kNoCorner || replay.o[x] == kNoCorner)
        return make_error(Error::kCorrupt, "internal error: a Lawson flip does not replay");
      const uint32_t y = replay.o[x];
      const uint32_t lv = 1 + std::max(level[x / 3], level[y / 3]);
      replay.flip(x);
      level[x / 3] = level[y / 3] = lv;
      level_of_edge[edge_key(cc, d)] = lv;
    }
  }
  EncodeIo flip_io;
  RoundStats stats;
  const bool rounds_ok = code_rounds(flip_io, c, p, flips.size(),
                                     [&](uint32_t u, uint32_t v, uint32_t round) {
                                       auto it = level_of_edge.find(edge_key(u, v));
                                       return it != level_of_edge.end() && it->second == round;
                                     },
                                     &stats);
  // The decoder's triangles matched to the input faces (sorted vertex triples); this is also
  // the final check that the rounds reproduce the mesh.
  std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> in_keys(tris.size() / 3), out_keys(c.triangle_count());
  for (uint32_t f = 0; f < in_keys.size(); ++f) in_keys[f] = {sorted_key(tris[3 * f], tris[3 * f + 1], tris[3 * f + 2]), f};
  for (uint32_t t = 0; t < out_keys.size(); ++t) out_keys[t] = {sorted_key(c.v[3 * t], c.v[3 * t + 1], c.v[3 * t + 2]), t};
  std::sort(in_keys.begin(), in_keys.end());
  std::sort(out_keys.begin(), out_keys.end());
  bool same = rounds_ok && in_keys.size() == out_keys.size();
  for (size_t i = 0; same && i < in_keys.size(); ++i) same = in_keys[i].first == out_keys[i].first;
  if (!same) return make_error(Error::kCorrupt, "internal error: the flip rounds did not reproduce the mesh");
  const std::vector<uint8_t> flip_bytes = flips.empty() ? std::vector<uint8_t>{} : flip_io.rc.finish();

  core::ByteWriter w;
  w.varint(n);
  w.u8(uint8_t((prep.clockwise ? kFlagClockwise : 0) | (has_z ? kFlagHasZ : 0) | (uint8_t(g.kind) << 3) |
               (linear ? kFlagLinear : 0) | (n > m ? kFlagLoose : 0)));
  w.varint(prep.loop_sizes.size());
  for (uint32_t k : prep.loop_sizes) w.varint(k);
  if (n > m) w.varint(n - m);
  const size_t conn_header = w.size();
  switch (g.kind) {
    case Grid::kQuantized: w.u8(uint8_t(g.bits)), w.f32(g.x0), w.f32(g.y0), w.f32(g.z0), w.f32(g.step); break;
    case Grid::kDecimal: w.u8(uint8_t(g.decimals)), w.varint(core::zigzag(g.ox)), w.varint(core::zigzag(g.oy)); break;
    case Grid::kBinary: w.varint(core::zigzag(g.exponent)), w.varint(core::zigzag(g.ox)), w.varint(core::zigzag(g.oy)); break;
  }
  if (!has_z) w.f32(n ? pos[2] : 0.0f);
  w.varint(geo_bytes.size());
  w.bytes(geo_bytes);
  const size_t geometry_end = w.size();
  w.varint(flips.size());
  w.bytes(flip_bytes);

  if (decoded_positions) {  // as decode_planar() computes them from the values coded above
    decoded_positions->resize(3ull * n);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t v = prep.order[i];
      float* out = decoded_positions->data() + 3 * size_t{i};
      out[0] = g.to_float_xy(xy[v].x, 0), out[1] = g.to_float_xy(xy[v].y, 1);
      out[2] = !has_z ? pos[2]
               : bits ? g.to_float_z(int64_t(std::nearbyint((double(pos[3 * v + 2]) - g.z0) / double(g.step))), true)
                      : pos[3 * v + 2];
    }
  }
  if (report) {
    report->vertex_order = prep.order;
    report->face_order.assign(c.triangle_count(), {0, 0});
    for (size_t i = 0; i < out_keys.size(); ++i) {
      const uint32_t t = out_keys[i].second, f = in_keys[i].second;
      const uint32_t first = c.v[3 * t];  // the output face starts here (reversal keeps it)
      uint32_t rot = 0;
      while (rot < 3 && rank[mesh.face(f)[rot]] != first) ++rot;
      report->face_order[t] = {f, rot};
    }
    report->flips = flips.size();
    report->rounds = stats.rounds;
    report->loops = uint32_t(prep.loop_sizes.size());
    report->clockwise = prep.clockwise, report->has_z = has_z;
    report->grid = g.kind, report->bits = g.bits, report->decimals = g.decimals;
    report->max_error = g.kind == Grid::kQuantized ? double(g.step) / 2 : 0.0;
    report->bytes_connectivity = conn_header + (w.size() - geometry_end);
    report->bytes_geometry = geometry_end - conn_header;
  }
  return std::move(w.buffer());
}

Result<Mesh> decode_planar(std::span<const uint8_t> section, PlanarReport* info) {
  core::ByteReader r(section);
  const uint64_t n = r.varint();
  const uint8_t flags = r.u8();
  const uint64_t loops = r.varint();
  if (!r.ok()) return make_error(Error::kTruncated, "delaunay2d header truncated");
  if (n >= (uint64_t{1} << 31)) return make_error(Error::kCorrupt, "vertex count out of range");
  if (flags & ~uint8_t(kFlagClockwise | kFlagIndexRule | kFlagHasZ | (3 << 3) | kFlagLinear | kFlagLoose))
    return make_error(Error::kCorrupt, "unknown delaunay2d flags");
  if (flags & kFlagIndexRule) return make_error(Error::kUnsupportedVersion, "the index tie-break rule is not supported");
  const uint8_t kind = (flags >> 3) & 3;
  if (kind > uint8_t(Grid::kBinary)) return make_error(Error::kCorrupt, "unknown coordinate grid");
  if (loops > n / 3) return make_error(Error::kCorrupt, "more border loops than vertices allow");
  std::vector<uint32_t> loop_sizes;
  uint64_t in_loops = 0;
  for (uint64_t i = 0; i < loops; ++i) {
    const uint64_t k = r.varint();
    if (!r.ok()) return make_error(Error::kTruncated, "loop sizes truncated");
    if (k < 3 || k > n - in_loops) return make_error(Error::kCorrupt, "border loop size out of range");
    in_loops += k;
    loop_sizes.push_back(uint32_t(k));
  }
  const uint64_t loose = (flags & kFlagLoose) ? r.varint() : 0;
  if (!r.ok()) return make_error(Error::kTruncated, "delaunay2d header truncated");
  if ((flags & kFlagLoose) && loose == 0) return make_error(Error::kCorrupt, "unreferenced vertex count of 0 flagged");
  if (loose > n - in_loops) return make_error(Error::kCorrupt, "unreferenced vertex count out of range");
  const uint64_t m = n - loose;
  if (loops == 0 && m) return make_error(Error::kCorrupt, "triangulated vertices without a border");
  const size_t geometry_start = r.position();
  GridMap g;
  g.kind = Grid(kind);
  switch (g.kind) {
    case Grid::kQuantized:
      g.bits = r.u8(), g.x0 = r.f32(), g.y0 = r.f32(), g.z0 = r.f32(), g.step = r.f32();
      if (g.bits < 1 || g.bits > uint32_t(kCoordBits) || !std::isfinite(g.x0) || !std::isfinite(g.y0) ||
          !std::isfinite(g.z0) || !std::isfinite(g.step))
        return make_error(Error::kCorrupt, "bad quantization grid");
      break;
    case Grid::kDecimal:
      g.decimals = r.u8(), g.ox = core::unzigzag(r.varint()), g.oy = core::unzigzag(r.varint());
      if (g.decimals > core::kMaxDecimals) return make_error(Error::kCorrupt, "bad decimal grid");
      break;
    case Grid::kBinary:
      g.exponent = int32_t(core::unzigzag(r.varint())), g.ox = core::unzigzag(r.varint()), g.oy = core::unzigzag(r.varint());
      if (g.exponent < -400 || g.exponent > 400) return make_error(Error::kCorrupt, "bad binary grid");
      break;
  }
  if (std::llabs(g.ox) > (int64_t{1} << 62) || std::llabs(g.oy) > (int64_t{1} << 62))
    return make_error(Error::kCorrupt, "grid offset out of range");
  const bool has_z = flags & kFlagHasZ;
  const float z_const = has_z ? 0.0f : r.f32();
  const uint64_t geo_size = r.varint();
  if (!r.ok() || geo_size > r.remaining()) return make_error(Error::kTruncated, "delaunay2d geometry truncated");
  std::vector<int64_t> values;
  {
    DecodeIo io(r.bytes(geo_size));
    if (!code_positions(io, values, n, g.kind == Grid::kQuantized, flags & kFlagLinear) || io.failed || io.rc.overrun() > 8)
      return make_error(values.size() < 3 * n ? Error::kTruncated : Error::kCorrupt, "delaunay2d positions corrupt or truncated");
  }
  const size_t geometry_end = r.position();
  const uint64_t flips = r.varint();
  if (!r.ok()) return make_error(Error::kTruncated, "flip count truncated");
  if (flips > flip_cap(m) || flips > m * (m ? m - 1 : 0) / 2) return make_error(Error::kCorrupt, "flip count beyond the format's cap");

  std::vector<Point> p(m);
  for (uint64_t i = 0; i < m; ++i) p[i] = {values[3 * i], values[3 * i + 1]};
  TriTable t;
  if (m) {
    QZ_TRY_ASSIGN(cdt, build_cdt(p, loop_sizes, cdt_work_limit(m)));
    t = std::move(cdt);
  }
  RoundStats stats;
  if (flips) {
    DecodeIo io(section.subspan(r.position()));
    if (!code_rounds(io, t, p, flips, [](uint32_t, uint32_t, uint32_t) { return false; }, &stats))
      return make_error(Error::kCorrupt, "corrupt flip stream: a round without a flip");
    if (io.rc.overrun() > 8) return make_error(Error::kTruncated, "flip stream truncated");
  }
  Mesh mesh;
  mesh.positions.resize(3 * n);
  for (uint64_t i = 0; i < n; ++i) {
    mesh.positions[3 * i] = g.to_float_xy(values[3 * i], 0);
    mesh.positions[3 * i + 1] = g.to_float_xy(values[3 * i + 1], 1);
    mesh.positions[3 * i + 2] = has_z ? g.to_float_z(values[3 * i + 2], g.kind == Grid::kQuantized) : z_const;
  }
  const bool cw = flags & kFlagClockwise;
  mesh.face_indices.reserve(t.v.size());
  mesh.face_offsets.reserve(t.triangle_count() + 1);
  mesh.face_offsets.push_back(0);
  for (uint32_t tri = 0; tri < t.triangle_count(); ++tri) {
    const uint32_t a = t.v[3 * tri], b = t.v[3 * tri + 1], c = t.v[3 * tri + 2];
    mesh.face_indices.insert(mesh.face_indices.end(), {a, cw ? c : b, cw ? b : c});
    mesh.face_offsets.push_back(uint32_t(mesh.face_indices.size()));
  }
  if (t.triangle_count() == 0) mesh.face_offsets.clear();
  if (info) {
    info->flips = flips, info->rounds = stats.rounds, info->loops = uint32_t(loops);
    info->clockwise = cw, info->has_z = has_z, info->grid = g.kind, info->bits = g.bits, info->decimals = g.decimals;
    info->max_error = g.kind == Grid::kQuantized ? double(g.step) / 2 : 0.0;
    info->bytes_geometry = geometry_end - geometry_start;
    info->bytes_connectivity = section.size() - info->bytes_geometry;
  }
  return mesh;
}

}  // namespace quadzip::planar
