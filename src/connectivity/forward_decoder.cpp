// Format v2 connectivity decoder: forward decoding with an exact boundary. Each popped gate
// reads one face through FaceCoder, the same code the encoder ran. Memory grows with the faces
// actually decoded; every count from the header is only an upper bound checked as we go.
#include <algorithm>
#include <memory>

#include "connectivity/forward_codec.h"
#include "connectivity/forward_io.h"
#include "core/byte_io.h"
#include "core/status.h"

namespace quadzip::conn {
namespace {

struct Header {
  uint32_t nv = 0, nq = 0, np = 0, nh = 0;
  bool two_way = false;
  uint64_t polygon_corners = 0;
  std::vector<std::pair<FaceKind, uint32_t>> roots;
  std::span<const uint8_t> coded;
};

Result<Header> parse_header(std::span<const uint8_t> section) {
  core::ByteReader in(section);
  Header h;
  const uint64_t nv = in.varint(), nq_flag = in.varint(), nq = nq_flag >> 2;
  const bool polygons = nq_flag & 1;
  h.two_way = (nq_flag & 2) != 0;
  const uint64_t np = polygons ? in.varint() : 0, pc = polygons ? in.varint() : 0;
  const uint64_t nh = in.varint(), nc = in.varint();
  if (!in.ok()) return make_error(Error::kTruncated, "connectivity header truncated");
  const uint64_t real_edges = 4 * nq + pc;
  if (nv > 0xfffffffeull || nq > 0x1fffffffull || np > 0x3fffffffull || pc > 0x7fffffffull ||
      pc < 3 * np || (polygons && np == 0) || nh > real_edges || nc > nq + np)
    return make_error(Error::kCorrupt, "connectivity counts out of range");
  if (nc > in.remaining()) return make_error(Error::kTruncated, "component headers truncated");
  h.nv = uint32_t(nv), h.nq = uint32_t(nq), h.np = uint32_t(np), h.nh = uint32_t(nh);
  h.polygon_corners = pc;
  uint64_t root_edges = 0, roots_of[3] = {0, 0, 0};
  for (uint64_t i = 0; i < nc; ++i) {
    const uint64_t x = in.varint();
    if (!in.ok()) return make_error(Error::kTruncated, "component headers truncated");
    const uint64_t kind = x & 3, k = x >> 2;
    if (kind > 2 || (kind == 0 ? k != 4 : (k < 3 || k > real_edges || (kind == 2 && k == 4))))
      return make_error(Error::kCorrupt, "bad component root");
    if (kind != 0) root_edges += k;
    ++roots_of[kind];
    h.roots.emplace_back(FaceKind(kind), uint32_t(k));
  }
  if (root_edges > real_edges + pc || roots_of[0] > nq || roots_of[1] > nh || roots_of[2] > np)
    return make_error(Error::kCorrupt, "component roots do not fit the counts");
  h.coded = in.bytes(in.remaining());  // the coded symbols run to the end of the section
  return h;
}

}  // namespace

Result<ForwardDecoded> read_forward_header(std::span<const uint8_t> section) {
  QZ_TRY_ASSIGN(h, parse_header(section));
  ForwardDecoded d;
  d.vertex_count = h.nv, d.quad_count = h.nq, d.polygon_count = h.np, d.hole_count = h.nh;
  d.component_count = uint32_t(h.roots.size());
  d.polygon_corners = h.polygon_corners;
  return d;
}

Result<ForwardDecoded> decode_forward_connectivity(std::span<const uint8_t> section, ForwardCost* cost,
                                                   bool want_twins) {
  QZ_TRY_ASSIGN(h, parse_header(section));
  auto corrupt = [](const char* why) { return make_error(Error::kCorrupt, why); };
  ForwardState s;
  // Reservations from the counts, which a forged header may inflate: at most what 2^20 faces,
  // or 64 faces per coded byte, would need (scans code 1-2 bytes per face, remeshed and
  // quadified ones up to ~20 faces per byte: nefertiti quadified twice 17; only very regular
  // meshes grow past it, with what is really decoded). Real half-edges are 4Q + PC; hole
  // half-edges twin some of them, a few percent on scans (1/64 is allowed for, if there are any).
  const uint64_t evidence = std::max<uint64_t>(uint64_t{1} << 20, 64ull * h.coded.size());
  const uint64_t all_faces = uint64_t{h.nq} + h.np + h.nh;
  const uint64_t faces_hint = std::min<uint64_t>({all_faces, 2ull * h.nv + 64, evidence});
  const uint64_t real_edges_declared = 4ull * h.nq + h.polygon_corners;
  const uint64_t hole_allowance = h.nh ? real_edges_declared / 64 : 0;
  const uint64_t edges_hint =
      faces_hint == all_faces ? std::min(real_edges_declared + hole_allowance + 64, 4 * evidence)
                              : 4 * faces_hint;
  s.reserve(edges_hint, std::min<uint64_t>(h.nv, edges_hint + 64));
  s.grow_up_to(real_edges_declared + real_edges_declared / 64 + 64, h.nv);
  if (want_twins) s.keep_twins();
  auto models = std::make_unique<ForwardModels>();
  DecodeIo io(h.coded);
  double costs[kCostKinds] = {};
  if (cost) io.meter.cost = costs;
  FaceCoder<DecodeIo> coder(io, s, *models);
  coder.two_way_ = h.two_way;
  ForwardDecoded out;
  out.vertex_count = h.nv, out.quad_count = h.nq, out.polygon_count = h.np, out.hole_count = h.nh;
  out.component_count = uint32_t(h.roots.size());
  // The faces other than quads, in order (first half-edge, degree, hole?): all the output's
  // compaction and offsets need, since every other face has four half-edges.
  struct SideFace {
    uint32_t base, k;
    bool hole;
  };
  std::vector<SideFace> side_faces;
  std::vector<uint32_t> stack, W;
  // A vertex on two hole faces would be two fans once the holes are removed.
  std::vector<uint8_t> on_hole;
  auto mark_hole = [&](uint32_t b, uint32_t k) {
    if (on_hole.size() < s.vertex_count()) on_hole.resize(std::max<size_t>(s.vertex_count(), 2 * on_hole.size()), 0);
    for (uint32_t i = 0; i < k; ++i)
      if (on_hole[s.from(b + i)]++) return false;
    return true;
  };
  const uint64_t real_edges = 4ull * h.nq + h.polygon_corners;
  uint64_t quads_left = h.nq, polygons_left = h.np, holes_left = h.nh, hole_edges = 0,
           polygon_corners_left = h.polygon_corners;
  for (auto [kind, k] : h.roots) {
    if (kind == FaceKind::kHole) --holes_left, hole_edges += k;
    else if (kind == FaceKind::kQuad) --quads_left;
    else if (k > polygon_corners_left) return corrupt("polygon roots exceed the polygon corners");
    else --polygons_left, polygon_corners_left -= k;
  }
  for (auto [kind, k] : h.roots) {
    if (s.vertex_count() + uint64_t{k} > h.nv) return corrupt("more vertices than declared");
    W.clear();
    for (uint32_t i = 0; i < k; ++i) W.push_back(s.add_vertex());
    const uint32_t b = s.add_root(W.data(), k);
    if (kind != FaceKind::kQuad) side_faces.push_back({b, k, kind == FaceKind::kHole});
    if (kind == FaceKind::kHole && !mark_hole(b, k)) return corrupt("a vertex on two holes");
    stack.push_back(b);
    while (!stack.empty()) {
      const uint32_t g = stack.back();
      stack.pop_back();
      if (s.paired(g)) continue;
      if (quads_left + polygons_left + holes_left == 0) return corrupt("more faces than declared");
      coder.max_hole_ = static_cast<uint32_t>(std::min<uint64_t>(real_edges - std::min(real_edges, hole_edges), 0xffffffffu));
      coder.max_polygon_ = static_cast<uint32_t>(std::min<uint64_t>(polygon_corners_left, 0xffffffffu));
      const FaceResult r = coder.code(g, quads_left > 0, polygons_left > 0, holes_left > 0, nullptr);
      if (io.failed) return corrupt("bad integer code");
      if (!r.ok) return corrupt(r.error);
      if (io.rc.overrun() > 8) return make_error(Error::kTruncated, "coded connectivity ends early");
      if (s.vertex_count() > h.nv) return corrupt("more vertices than declared");
      if (r.kind != FaceKind::kQuad) side_faces.push_back({r.base, r.k, r.hole});
      if (r.kind == FaceKind::kHole) {
        --holes_left, hole_edges += r.k;
        if (!mark_hole(r.base, r.k)) return corrupt("a vertex on two holes");
      } else {
        if (r.kind == FaceKind::kQuad) --quads_left;
        else --polygons_left, polygon_corners_left -= r.k;  // r.k <= max_polygon_
      }
      push_run_gates(stack, r, coder.hole_vis, coder.hole_bnd);
    }
    if (s.boundary_edges() != 0) return corrupt("component not closed");
  }
  if (quads_left || polygons_left || holes_left || polygon_corners_left)
    return corrupt("fewer faces than declared");
  out.unverified_edges = std::move(coder.unverified_edges);
  // The corners are the half-edges' start vertices in order, the hole faces' left out: the
  // state's array becomes the output (compacted in place where there are holes), no copy.
  const uint32_t half_edges = s.half_edge_count();
  std::vector<uint32_t> corners = s.take_from();
  constexpr uint32_t kNone = ForwardState::kNone;
  if (want_twins) out.twins = s.take_twins();
  // Twins through the compaction below: each kept half-edge's new index, kNone for a hole's.
  std::vector<uint32_t> kept_as;
  const bool holes = std::any_of(side_faces.begin(), side_faces.end(), [](const SideFace& f) { return f.hole; });
  if (want_twins && holes) kept_as.assign(half_edges, kNone);
  if (!side_faces.empty()) {
    if (h.np) out.offsets.reserve(size_t{h.nq} + h.np + 1), out.offsets.push_back(0);
    size_t w = 0;  // corners kept so far (w <= b: hole faces are dropped)
    uint32_t b = 0;
    auto keep = [&](uint32_t k) {
      if (!kept_as.empty())
        for (uint32_t i = 0; i < k; ++i) kept_as[b + i] = uint32_t(w + i);
      if (w != b) std::copy(corners.begin() + b, corners.begin() + b + k, corners.begin() + long(w));
      w += k, b += k;
      if (h.np) out.offsets.push_back(uint32_t(w));
    };
    for (size_t i = 0; i <= side_faces.size(); ++i) {
      const uint32_t quads_end = i < side_faces.size() ? side_faces[i].base : half_edges;
      if (h.np) {
        while (b < quads_end) keep(4);  // one offset per quad
      } else {
        keep(quads_end - b);  // a run of quads in one move
      }
      if (i == side_faces.size()) break;
      if (side_faces[i].hole) b += side_faces[i].k;
      else keep(side_faces[i].k);
    }
    corners.resize(w);
  }
  if (!kept_as.empty()) {
    std::vector<uint32_t> twins(corners.size());
    for (uint32_t old = 0; old < half_edges; ++old)
      if (kept_as[old] != kNone) twins[kept_as[old]] = out.twins[old] < half_edges ? kept_as[out.twins[old]] : kNone;
    out.twins = std::move(twins);
  }
  out.corners = std::move(corners);
  if (cost) {
    cost->opcodes = costs[kCostOps] / 8, cost->holes = costs[kCostHoles] / 8;
    cost->aux = costs[kCostAux] / 8;
    cost->header_bytes = section.size() - h.coded.size();
  }
  return out;
}

}  // namespace quadzip::conn
