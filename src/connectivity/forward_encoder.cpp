// Format v2 connectivity encoder: the conquest of encoder.cpp, but run on the decoder's own
// forward state so that every context and token is computed exactly as the decoder will.
#include <algorithm>
#include <memory>

#include "connectivity/forward_codec.h"
#include "connectivity/forward_ablation.h"
#include "connectivity/forward_io.h"
#include "core/byte_io.h"
#include "core/status.h"

namespace quadzip::conn {

namespace {

// One coding of the whole section, targets along the loop one way or (two_way) both.
Result<std::vector<uint8_t>> encode_pass(const EdgeTable& t, ConquestOrder* order, ForwardCost* cost,
                                         bool two_way, uint32_t context_mask) {
  constexpr uint32_t kN = ForwardState::kNone;
  const std::vector<uint32_t> roots = conquest_roots(t);
  auto kind_of = [&](FaceId f) {
    return t.is_hole(f) ? FaceKind::kHole : t.is_polygon(f) ? FaceKind::kPolygon : FaceKind::kQuad;
  };
  uint64_t polygon_corners = 0;
  for (uint32_t p = 0; p < t.polygon_count(); ++p)
    polygon_corners += t.face_degree(FaceId(t.quad_count() + p));
  core::ByteWriter header;
  header.varint(t.vertex_count());
  // Pure-quad meshes pay nothing for polygons: a flag in the quad count's low bit, and the
  // two-way target flag above it.
  const uint64_t flags = uint64_t{two_way} << 1 | (t.polygon_count() > 0);
  header.varint(uint64_t{t.quad_count()} << 2 | flags);
  if (t.polygon_count()) {
    header.varint(t.polygon_count());
    header.varint(polygon_corners);
  }
  header.varint(t.hole_count());
  header.varint(roots.size());
  for (uint32_t r : roots)
    header.varint(uint64_t{t.face_degree(FaceId(r))} << 2 | uint64_t(kind_of(FaceId(r))));

  ForwardState s;
  s.reserve(t.half_edge_count(), t.vertex_count());
  auto models = std::make_unique<ForwardModels>();
  EncodeIo io;
  double costs[kCostKinds] = {};
  if (cost) io.meter.cost = costs;
  FaceCoder<EncodeIo> coder(io, s, *models);
  coder.max_hole_ = static_cast<uint32_t>(std::max<uint64_t>(3, 4ull * t.quad_count() + polygon_corners));
  coder.max_polygon_ = static_cast<uint32_t>(std::max<uint64_t>(3, polygon_corners));
  coder.mask_ = context_mask;
  coder.two_way_ = two_way;

  // Table half-edge -> decoder half-edge, from where each conquered face starts in the decoder
  // (dec_base, kN while not conquered) and which of its corners was the gate (the decoder's
  // corner 0): 5 bytes per quad instead of an array per half-edge. The way back is needed only
  // for gates, so it rides on the stack next to each gate (table_stack).
  const uint32_t nq = t.quad_count();
  std::vector<uint32_t> dec_base(t.face_count(), kN), side_gate(t.face_count() - nq), table_stack;
  std::vector<uint8_t> quad_gate(nq);
  auto conquered = [&](FaceId f, uint32_t base, uint32_t gate_pos) {
    dec_base[f.v] = base;
    if (f.v < nq) quad_gate[f.v] = uint8_t(gate_pos);
    else side_gate[f.v - nq] = gate_pos;
  };
  auto done = [&](FaceId f) { return dec_base[f.v] != kN; };
  auto dec_of = [&](HalfEdgeId h) {
    const FaceId f = t.face(h);
    const uint32_t pos = h.v - t.face_start(f).v;
    if (f.v < nq) return dec_base[f.v] + ((pos - quad_gate[f.v]) & 3u);
    const uint32_t deg = t.face_degree(f);
    return dec_base[f.v] + (pos + deg - side_gate[f.v - nq]) % deg;
  };
  std::vector<uint32_t> dec_vertex(t.vertex_count(), kN);
  std::vector<uint32_t> vorder, stack, local, W;
  std::vector<std::pair<uint32_t, uint32_t>> forder;
  vorder.reserve(t.vertex_count());
  forder.reserve(t.quad_count());
  FaceTruth truth;
  // Roots are known to both sides from the header: only the other faces are left to code.
  uint32_t holes_left = t.hole_count(), quads_left = t.quad_count(), polygons_left = t.polygon_count();
  for (uint32_t r : roots) {
    const FaceKind k = kind_of(FaceId(r));
    k == FaceKind::kHole ? --holes_left : k == FaceKind::kQuad ? --quads_left : --polygons_left;
  }

  for (uint32_t root : roots) {
    const FaceId rf(root);
    const uint32_t k = t.face_degree(rf);
    W.clear();
    for (uint32_t i = 0; i < k; ++i) W.push_back(s.add_vertex());
    const uint32_t b = s.add_root(W.data(), k);
    HalfEdgeId h = t.face_start(rf);
    for (uint32_t i = 0; i < k; ++i, h = t.next(h)) {
      dec_vertex[t.start(h).v] = W[i];
      vorder.push_back(t.start(h).v);
    }
    conquered(rf, b, 0);
    if (!t.is_hole(rf)) forder.emplace_back(t.input_face(rf), 0);
    stack.push_back(b);
    table_stack.push_back(t.face_start(rf).v);
    while (!stack.empty()) {
      const uint32_t g = stack.back(), g_table = table_stack.back();
      stack.pop_back(), table_stack.pop_back();
      if (s.paired(g)) continue;  // its face was reached another way
      const HalfEdgeId gate = t.twin(HalfEdgeId(g_table));
      const FaceId f = t.face(gate);
      const uint32_t deg = t.face_degree(f);
      local.clear();
      for (HalfEdgeId x = gate; local.size() < deg; x = t.next(x)) local.push_back(x.v);
      truth.kind = kind_of(f);
      truth.k = deg;
      truth.vis.assign(deg, 1);
      truth.bnd.assign(deg, 0);
      truth.twin.assign(deg, kN);
      truth.vert.assign(deg, kN);
      for (uint32_t i = 0; i < deg; ++i) {
        const uint32_t v = t.start(HalfEdgeId(local[i])).v;
        truth.vert[i] = dec_vertex[v];
        truth.vis[i] = dec_vertex[v] != kN;
        const uint32_t o = t.twin(HalfEdgeId(local[i])).v;
        if (i > 0 && done(t.face(HalfEdgeId(o)))) truth.bnd[i] = 1, truth.twin[i] = dec_of(HalfEdgeId(o));
      }
      const FaceResult r = coder.code(g, quads_left > 0, polygons_left > 0, holes_left > 0, &truth);
      if (!r.ok) return make_error(Error::kCorrupt, std::string("forward coder: ") + r.error);
      for (uint32_t i = 0; i < deg; ++i) {
        const uint32_t v = t.start(HalfEdgeId(local[i])).v;
        if (truth.vis[i] ? s.from(r.base + i) != truth.vert[i] : false)
          return make_error(Error::kCorrupt, "forward coder: vertex mismatch");
        if (!truth.vis[i]) {
          dec_vertex[v] = s.from(r.base + i);
          vorder.push_back(v);
        }
      }
      conquered(f, r.base, gate.v - t.face_start(f).v);
      if (truth.kind == FaceKind::kHole) {
        --holes_left;
      } else {
        truth.kind == FaceKind::kQuad ? --quads_left : --polygons_left;
        forder.emplace_back(t.input_face(f), gate.v - t.face_start(f).v);
      }
      const size_t pushed = stack.size();
      push_run_gates(stack, r, coder.hole_vis, coder.hole_bnd);
      for (size_t j = pushed; j < stack.size(); ++j) table_stack.push_back(local[stack[j] - r.base]);
    }
  }
  for (uint32_t v = 0; v < t.vertex_count(); ++v)
    if (dec_vertex[v] == kN) vorder.push_back(v);

  std::vector<uint8_t> coded = io.rc.finish();
  core::ByteWriter out;
  out.bytes(header.buffer());
  out.bytes(coded);  // runs to the end of the section
  if (cost) {
    cost->opcodes = costs[kCostOps] / 8, cost->holes = costs[kCostHoles] / 8;
    cost->aux = costs[kCostAux] / 8;
    cost->header_bytes = out.size() - coded.size();
  }
  if (order) {
    order->vertex_order = std::move(vorder);
    order->face_order = std::move(forder);
  }
  return std::move(out.buffer());
}

}  // namespace

Result<std::vector<uint8_t>> encode_forward_connectivity(const EdgeTable& t, ConquestOrder* order, ForwardCost* cost) {
  return encode_forward_connectivity_with_contexts(t, order, cost, 15);
}

Result<std::vector<uint8_t>> encode_forward_connectivity_with_contexts(const EdgeTable& t, ConquestOrder* order,
                                                                       ForwardCost* cost, uint32_t context_mask) {
  // Two-way targets pay on triangles (a split's third vertex is nearly always just behind the
  // gate) but cost a direction bit per target, which a pure-quad mesh does not win back: it is
  // coded forward only. A mixed mesh of up to kTryBoth faces is coded both ways and the
  // smaller kept; a larger one two-way.
  constexpr uint32_t kTryBoth = 200000;
  if (t.polygon_count() == 0) return encode_pass(t, order, cost, false, context_mask);
  auto two = encode_pass(t, order, cost, true, context_mask);
  if (!two.ok() || t.face_count() > kTryBoth) return two;
  // The conquest order does not depend on how targets are coded: only the bytes and costs differ.
  ForwardCost one_cost;
  auto one = encode_pass(t, nullptr, cost ? &one_cost : nullptr, false, context_mask);
  if (!one.ok() || one.value().size() >= two.value().size()) return two;
  if (cost) *cost = one_cost;
  return one;
}

}  // namespace quadzip::conn
