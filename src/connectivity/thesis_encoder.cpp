// Quad conquest encoder: thesis 4.3 (Algorithms 2 and 4) as made precise by
// design/connectivity.md section 4. Faces are conquered from one root per component through
// a gate stack; each conquered face writes one opcode (Q1..Q13 by Table 4.1, or a HOLE
// record for a virtual hole face). A face whose edge faces a still-pending gate writes a
// handle record (an S* quad, genus > 0): exactly 2g of them per closed capped component.
#include "connectivity/thesis_encoder.h"

#include "connectivity/opcodes.h"

namespace quadzip::conn {
namespace {
constexpr uint32_t kNone = 0xffffffffu;
}  // namespace

ConnectivityCode encode_thesis_connectivity(const EdgeTable& t, ConquestOrder* order) {
  ConnectivityCode code;
  code.vertex_count = t.vertex_count();
  code.quad_count = t.quad_count();
  code.hole_count = t.hole_count();
  code.ops.reserve(t.face_count());

  std::vector<uint8_t> face_done(t.face_count(), 0), vertex_seen(t.vertex_count(), 0);
  // Pending gates by source half-edge: (decoder face index, local index) or kNone.
  std::vector<uint32_t> pending_face(t.half_edge_count(), kNone);
  std::vector<uint32_t> pending_local(t.half_edge_count(), 0);
  std::vector<uint32_t> stack;
  std::vector<uint32_t> local;  // l_0..l_{k-1} of the current face
  std::vector<uint32_t> gates;  // run-head local indices of the current face
  std::vector<uint32_t> vorder;
  vorder.reserve(t.vertex_count());
  std::vector<std::pair<uint32_t, uint32_t>> forder;
  forder.reserve(t.quad_count());
  uint32_t face_index = 0;  // decoder face index: every conquered face, roots and holes too

  for (uint32_t root : conquest_roots(t)) {
    const FaceId rf(root);
    const uint32_t k = t.face_degree(rf);
    code.roots.push_back({t.is_hole(rf), k});
    face_done[root] = 1;
    HalfEdgeId h = t.face_start(rf);
    const HalfEdgeId h0 = h;
    for (uint32_t i = 0; i < k; ++i, h = t.next(h)) {
      vertex_seen[t.start(h).v] = 1;
      vorder.push_back(t.start(h).v);
    }
    if (!t.is_hole(rf)) forder.emplace_back(t.input_face(rf), 0);
    pending_face[h0.v] = face_index++;
    pending_local[h0.v] = 0;
    stack.push_back(h0.v);

    while (!stack.empty()) {
      const uint32_t src = stack.back();
      stack.pop_back();
      if (pending_face[src] == kNone) continue;  // glued by a handle record (S*)
      pending_face[src] = kNone;
      const HalfEdgeId gate = t.twin(HalfEdgeId(src));
      const FaceId f = t.face(gate);
      const uint32_t deg = t.face_degree(f);
      local.clear();
      for (HalfEdgeId x = gate; local.size() < deg; x = t.next(x)) local.push_back(x.v);
      auto visited = [&](uint32_t i) { return vertex_seen[t.start(HalfEdgeId(local[i])).v] != 0; };
      auto boundary = [&](uint32_t i) {
        return face_done[t.face(t.twin(HalfEdgeId(local[i]))).v] != 0;
      };
      const uint32_t fidx = face_index++;
      if (!t.is_hole(f)) {
        forder.emplace_back(t.input_face(f), gate.v & 3);
        code.ops.push_back(kOpOfKey[case_key(boundary(3), boundary(2), boundary(1), visited(2),
                                             visited(3))]);
      } else {
        code.ops.push_back(kOpHole);
        code.hole_degrees.push_back(deg);
        for (uint32_t i = 2; i < deg; ++i) code.hole_bits.push_back(visited(i));
        for (uint32_t i = 1; i < deg; ++i) code.hole_bits.push_back(boundary(i));
      }
      // S* detection: an edge of f facing a pending gate means the branch behind that gate
      // was conquered another way; record the pair and cancel the gate.
      for (uint32_t i = 1; i < deg; ++i) {
        const uint32_t o = t.twin(HalfEdgeId(local[i])).v;
        if (pending_face[o] != kNone) {
          code.handles.push_back({fidx, i, pending_face[o], pending_local[o]});
          pending_face[o] = kNone;
        }
      }
      // Gates are decided before the new vertices are marked: vvis is "visited before f".
      gates.clear();
      for_each_run_gate(deg, visited, boundary, [&](uint32_t i) { gates.push_back(i); });
      face_done[f.v] = 1;
      for (uint32_t i = 2; i < deg; ++i) {
        const uint32_t v = t.start(HalfEdgeId(local[i])).v;
        if (!vertex_seen[v]) {
          vertex_seen[v] = 1;
          vorder.push_back(v);
        }
      }
      // Push in descending local index so that the nearest run (n for a quad) pops first.
      for (size_t j = gates.size(); j-- > 0;) {
        const uint32_t g = local[gates[j]];
        pending_face[g] = fidx;
        pending_local[g] = gates[j];
        stack.push_back(g);
      }
    }
  }
  for (uint32_t v = 0; v < t.vertex_count(); ++v)
    if (!vertex_seen[v]) vorder.push_back(v);  // isolated vertices come last
  if (order) {
    order->vertex_order = std::move(vorder);
    order->face_order = std::move(forder);
  }
  return code;
}

}  // namespace quadzip::conn
