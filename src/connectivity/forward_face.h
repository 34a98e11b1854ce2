// One face of the forward connectivity coder (format v2; design/entropy.md sections 3 and 5),
// written once for both directions: `Io` is either the encoding side, which is handed the true
// answers (a FaceTruth) and writes them, or the decoding side, which reads them. Both run this
// same code on the same ForwardState, so they cannot drift apart.
//
// Per face: a HOLE flag (only while holes remain); for a quad the binarised opcode P, N, V2,
// V3, F (entropy.md 5.2) with context (decision, bits so far, degree so far of w0 and w1, and
// of w3 / w2 once P / N identified them); for a hole its degree, vertex bits and unforced edge
// bits. A boundary edge next to the gate is the neighbouring boundary edge, except at a pinched
// vertex, where a pin token picks it among the vertex's other boundary corners. Edges and
// vertices that no chain reaches are target tokens: a forward distance along the loop, or a
// global index past a bounded walk.
#pragma once

#include <cassert>
#include <cstdint>
#include <vector>

#include "connectivity/forward_state.h"
#include "connectivity/opcodes.h"
#include "entropy/gamma.h"

namespace quadzip::conn {

inline constexpr uint32_t kTargetWalk = 4096;  // longest loop walk for a target token

enum class FaceKind : uint8_t { kQuad = 0, kHole = 1, kPolygon = 2 };

// What the encoder knows about the face it is about to conquer (decoder ids).
struct FaceTruth {
  FaceKind kind = FaceKind::kQuad;
  uint32_t k = 4;
  std::vector<uint8_t> vis, bnd;      // per local index, as in the HOLE record
  std::vector<uint32_t> twin;         // decoder half-edge of each boundary edge's twin
  std::vector<uint32_t> vert;         // decoder vertex of each visited vertex
};

enum CostKind { kCostOps, kCostHoles, kCostAux, kCostKinds };

struct ForwardModels {
  // A quad's decisions P, N, V2, V3, F are at most five, so the decision-tree node that names
  // the last one is below 32 (1, then 2-3, 4-7, 8-15, 16-31): 32 nodes, not 64, which halves
  // the table that every coding zeroes first (0.66 MB; a small mesh's decode paid 4 % for it).
  static constexpr int kNodes = 32, kDeg = 8, kDegX = 9;
  entropy::ZeroedArray<entropy::AdaptiveBit> op;  // [node][d0][d1][d2x][d3x]
  entropy::AdaptiveBit nonquad_flag[kDeg][kDeg];   // the face is not a quad
  entropy::AdaptiveBit hole_flag[kDeg][kDeg];      // ... and it is a hole, not a polygon
  struct Side {                                    // faces of any degree: holes, polygons
    entropy::AdaptiveGamma degree;
    entropy::AdaptiveBit vbit[2], ebit[2][2];
  } side[2];                                       // [0] holes, [1] polygons
  entropy::AdaptiveBit target_near[2], target_back[2];
  entropy::AdaptiveGamma target_distance[4];       // [kind + 2 * backward]
  // Triangles: [decision][d(w0)][d(w1)][a][b], decision 0-3 (+ 4 on a loop of three edges);
  // see FaceCoder::triangle.
  entropy::ZeroedArray<entropy::AdaptiveBit> tri;
  ForwardModels() : op(size_t(kNodes) * kDeg * kDeg * kDegX * kDegX), tri(size_t(8) * kDeg * kDeg * kDegX * kDegX) {}
  entropy::AdaptiveBit& tri_model(uint32_t decision, uint32_t d0, uint32_t d1, uint32_t a, uint32_t b) {
    return tri[(((size_t(decision) * kDeg + d0) * kDeg + d1) * kDegX + a) * kDegX + b];
  }
};

struct FaceResult {
  bool ok = true;
  const char* error = nullptr;
  FaceKind kind = FaceKind::kQuad;
  bool hole = false;                     // kind == kHole
  uint32_t k = 0;
  uint32_t base = ForwardState::kNone;  // first half-edge of the attached face
  // The face's visited and boundary bits for the run rule: here for quads and triangles
  // (own_bits), else in the coder's hole_vis / hole_bnd.
  bool own_bits = false;
  uint8_t vis[4];
  uint8_t bnd[4];
};

// Codes the face across gate g and attaches it. `truth` is null when decoding.
// `hole_vis`/`hole_bnd` are scratch buffers for hole faces.
template <class Io>
class FaceCoder {
 public:
  FaceCoder(Io& io, ForwardState& s, ForwardModels& m) : io_(io), s_(s), m_(m) {}

  std::vector<uint8_t> hole_vis, hole_bnd;  // the last side face's bits (for the run rule)
  // Decoding: new edges between vertices that existed before their face (ForwardDecoded).
  std::vector<std::pair<uint32_t, uint32_t>> unverified_edges;

  // The caller guarantees that at least one kind is left.
  FaceResult code(uint32_t g, bool quads_left, bool polygons_left, bool holes_left,
                  const FaceTruth* truth) {
    truth_ = truth;
    g_ = g;
    vertices_before_ = s_.vertex_count();
    FaceResult r;
    const uint32_t w0 = s_.to(g), w1 = s_.from(g);
    d0_ = deg(w0), d1_ = deg(w1);
    const FaceKind want = truth ? truth->kind : FaceKind::kQuad;
    bool quad = quads_left;
    io_.set_cost(kCostHoles);
    if (quads_left && (polygons_left || holes_left))
      quad = !io_.bit(m_.nonquad_flag[d0_][d1_], want != FaceKind::kQuad);
    bool hole = false;
    if (!quad) {
      hole = holes_left;
      if (holes_left && polygons_left) hole = io_.bit(m_.hole_flag[d0_][d1_], want == FaceKind::kHole);
    }
    r.kind = quad ? FaceKind::kQuad : hole ? FaceKind::kHole : FaceKind::kPolygon;
    r.hole = hole;
    if (quad) {
      if (!quad_face(r, w0, w1)) return fail(r);
    } else {
      if (!side_face(r, w0, w1, hole)) return fail(r);
    }
    return r;
  }

 private:
  uint32_t deg(uint32_t v) const { uint32_t d = s_.degree(v); return d < 7 ? d : 7; }
  FaceResult& fail(FaceResult& r) {
    r.ok = false;
    if (!r.error) r.error = error_ ? error_ : "inconsistent connectivity";
    return r;
  }
  bool bad(const char* why) {
    error_ = why;
    return false;
  }

  entropy::AdaptiveBit& op_model(uint32_t node, uint32_t d2x, uint32_t d3x) {
    // The context mask exists only for measuring what each context is worth (bench/); both
    // sides of a real stream use the full context.
    const uint32_t d0 = mask_ & 1 ? d0_ : 0, d1 = mask_ & 2 ? d1_ : 0;
    if (!(mask_ & 4)) d2x = d3x = 0;
    if (!(mask_ & 8)) node = 1;
    assert(node < uint32_t(ForwardModels::kNodes));
    return m_.op[(((size_t(node) * 8 + d0) * 8 + d1) * 9 + d2x) * 9 + d3x];
  }

  // The twin of a new edge that ends at v (its twin ends at v): the local candidate, or a pin
  // among the other boundary corners of a pinched v. `truth` is the encoder's answer.
  bool resolve_end(uint32_t v, uint32_t cand, uint32_t truth, uint32_t& out) {
    if (!s_.pinched(v)) {
      if (truth_ && truth != cand) return bad("pin hypothesis violated (end)");
      out = cand;
      return true;
    }
    // Candidates: bprev of each boundary out-edge of v, except the local one.
    const uint32_t skip = cand == ForwardState::kNone ? cand : s_.next_boundary(cand);
    return pick(v, skip, truth == ForwardState::kNone ? truth : s_.next_boundary(truth), out,
                /*end=*/true);
  }
  bool resolve_start(uint32_t v, uint32_t cand, uint32_t truth, uint32_t& out) {
    if (!s_.pinched(v)) {
      if (truth_ && truth != cand) return bad("pin hypothesis violated (start)");
      out = cand;
      return true;
    }
    return pick(v, cand, truth, out, /*end=*/false);
  }
  bool pick(uint32_t v, uint32_t skip, uint32_t truth_out, uint32_t& out, bool end) {
    const uint32_t n = s_.boundary_out(v) - 1;
    uint32_t index = 0;
    if (truth_) {
      if (truth_out == skip) return bad("pin at the local candidate");
      uint32_t i = 0;
      bool found = false;
      for (uint32_t e = s_.first_out(v); e != ForwardState::kNone; e = s_.next_out(e)) {
        if (e == skip) continue;
        if (e == truth_out) { index = i; found = true; break; }
        ++i;
      }
      if (!found) return bad("pin not among the corners");
    }
    io_.set_cost(kCostAux);
    index = io_.uniform(n, index);
    uint32_t i = 0;
    for (uint32_t e = s_.first_out(v); e != ForwardState::kNone; e = s_.next_out(e)) {
      if (e == skip) continue;
      if (i++ == index) {
        out = end ? s_.prev_boundary(e) : e;
        return true;
      }
    }
    return bad("pin index out of range");
  }

  // A boundary edge no chain reaches (kind 0) or a visited vertex touching no resolved edge
  // (kind 1): distance along the loop from the gate, or a global index. From format 6 on the
  // distance may also run backward (a direction bit): a triangle split's third vertex is
  // nearly always two or three edges *behind* the gate (nefertiti: 4,672 of 5,018 splits), far
  // forward around the loop.
  bool target(int kind, uint32_t truth, uint32_t& out) {
    io_.set_cost(kCostAux);
    auto walk = [&](bool back) -> uint32_t {
      uint32_t x = g_;
      for (uint32_t d = 1; d <= kTargetWalk; ++d) {
        x = back ? s_.prev_boundary(x) : s_.next_boundary(x);
        if (x == g_) break;
        if (kind == 0 ? x == truth : s_.from(x) == truth) return d;
      }
      return 0;
    };
    uint32_t dist = 0;
    bool back = false;
    if (truth_) {
      dist = walk(false);
      if (two_way_) {
        const uint32_t db = walk(true);
        if (db != 0 && (dist == 0 || db < dist)) dist = db, back = true;
      }
    }
    const bool near = io_.bit(m_.target_near[kind], dist != 0);
    if (near) {
      if (two_way_) back = io_.bit(m_.target_back[kind], back);
      dist = entropy::code_gamma(io_, m_.target_distance[kind + 2 * back], dist - 1) + 1;
      if (dist > kTargetWalk) return bad("target distance too large");
      uint32_t x = g_;
      for (uint32_t d = 0; d < dist; ++d) x = back ? s_.prev_boundary(x) : s_.next_boundary(x);
      out = kind == 0 ? x : s_.from(x);
    } else {
      const uint32_t n = kind == 0 ? s_.half_edge_count() : s_.vertex_count();
      out = io_.uniform(n, truth_ ? truth : 0);
    }
    if (kind == 0 && (out == g_ || s_.paired(out)))
      return bad("edge target not on the boundary");
    if (kind == 1 && !s_.on_boundary(out)) return bad("vertex target not on the boundary");
    return true;
  }

  bool quad_face(FaceResult& r, uint32_t w0, uint32_t w1) {
    constexpr uint32_t kN = ForwardState::kNone;
    uint32_t W[4] = {w0, w1, kN, kN};
    uint32_t tw[4] = {kN, kN, kN, kN};
    const FaceTruth* t = truth_;
    io_.set_cost(kCostOps);
    uint32_t node = 1;
    const bool P = io_.bit(op_model(node, 0, 0), t && t->bnd[3]);
    node = node * 2 + P;
    uint32_t d3x = 0, d2x = 0;
    if (P) {
      if (!resolve_start(w0, s_.next_boundary(g_), t ? t->twin[3] : kN, tw[3])) return false;
      W[3] = s_.to(tw[3]);
      d3x = deg(W[3]) + 1;
      io_.set_cost(kCostOps);
    }
    const bool N = io_.bit(op_model(node, 0, d3x), t && t->bnd[1]);
    node = node * 2 + N;
    if (N) {
      if (!resolve_end(w1, s_.prev_boundary(g_), t ? t->twin[1] : kN, tw[1])) return false;
      W[2] = s_.from(tw[1]);
      d2x = deg(W[2]) + 1;
      io_.set_cost(kCostOps);
    }
    bool v2 = true, v3 = true;
    if (!N) {
      v2 = io_.bit(op_model(node, d2x, d3x), t && t->vis[2]);
      node = node * 2 + v2;
    }
    if (!P) {
      v3 = io_.bit(op_model(node, d2x, d3x), t && t->vis[3]);
      node = node * 2 + v3;
    }
    bool F = false;
    if (v2 && v3) F = io_.bit(op_model(node, d2x, d3x), t && t->bnd[2]);
    if (F) {
      if (N) {
        if (!resolve_end(W[2], s_.prev_boundary(tw[1]), t ? t->twin[2] : kN, tw[2])) return false;
      } else if (P) {
        if (!resolve_start(W[3], s_.next_boundary(tw[3]), t ? t->twin[2] : kN, tw[2])) return false;
      } else if (!target(0, t ? t->twin[2] : kN, tw[2])) {
        return false;
      }
      // l2 runs W2 -> W3; its twin runs W3 -> W2.
      if (W[2] == kN) W[2] = s_.to(tw[2]);
      if (W[3] == kN) W[3] = s_.from(tw[2]);
    }
    const bool vis[4] = {true, true, v2, v3};
    for (int i = 2; i < 4; ++i)
      if (vis[i] && W[i] == kN && !target(1, t ? t->vert[i] : kN, W[i])) return false;
    for (int i = 2; i < 4; ++i)
      if (!vis[i]) W[i] = s_.add_vertex();
    if (!check_and_attach<4>(r, W, tw, 4)) return false;
    r.k = 4;
    r.own_bits = true;
    for (int i = 0; i < 4; ++i) r.vis[i] = vis[i];
    r.bnd[0] = 0, r.bnd[1] = N, r.bnd[2] = F, r.bnd[3] = P;
    return true;
  }

  // A triangle, coded like a quad (design note: P_3 = 5 cases, Edgebreaker's CLERS): P (edge 2,
  // w2 -> w0, on the boundary), N (edge 1), V2 if neither. Their context: the degrees so far of
  // w0 and w1, and of the boundary vertices a P or an N would close onto, x after w0 and y
  // before w1 (at a pinched vertex a pin may pick another, but these are only contexts); after
  // a P, whether w2 is y. On the corpus's nine triangle meshes the degrees of x and y took the
  // connectivity from 49,429 to 42,550 bytes (docs/JOURNAL.md, session 15).
  bool triangle(FaceResult& r, uint32_t w0, uint32_t w1) {
    constexpr uint32_t kN = ForwardState::kNone;
    uint32_t W[3] = {w0, w1, kN}, tw[3] = {kN, kN, kN};
    const FaceTruth* t = truth_;
    io_.set_cost(kCostOps);
    const uint32_t ahead = s_.next_boundary(g_), behind = s_.prev_boundary(g_);
    const uint32_t x = s_.to(ahead), y = s_.from(behind);
    const uint32_t dx = deg(x) + 1, dy = deg(y) + 1, loop3 = x == y ? 4 : 0;
    const bool P = io_.bit(m_.tri_model(0 + loop3, d0_, d1_, dx, dy), t && t->bnd[2]);
    uint32_t d2x = 0;
    if (P) {
      if (!resolve_start(w0, ahead, t ? t->twin[2] : kN, tw[2])) return false;
      W[2] = s_.to(tw[2]);
      d2x = deg(W[2]) + 1;
      io_.set_cost(kCostOps);
    }
    const bool N = P ? io_.bit(m_.tri_model(2 + loop3, d0_, d1_, W[2] == y ? 0 : d2x, dy), t && t->bnd[1])
                     : io_.bit(m_.tri_model(1 + loop3, d0_, d1_, dy, dx), t && t->bnd[1]);
    if (N) {
      if (!resolve_end(w1, behind, t ? t->twin[1] : kN, tw[1])) return false;
      if (W[2] == kN) W[2] = s_.from(tw[1]);
      io_.set_cost(kCostOps);
    }
    bool v2 = P || N;
    if (!v2) v2 = io_.bit(m_.tri_model(3 + loop3, d0_, d1_, dx, dy), t && t->vis[2]);
    if (v2 && W[2] == kN && !target(1, t ? t->vert[2] : kN, W[2])) return false;
    if (!v2) W[2] = s_.add_vertex();
    if (!check_and_attach(r, W, tw, 3)) return false;
    r.k = 3;
    r.own_bits = true;
    r.vis[0] = r.vis[1] = 1, r.vis[2] = v2;
    r.bnd[0] = 0, r.bnd[1] = N, r.bnd[2] = P;
    return true;
  }

  // A hole face or a real polygon: degree, vertex bits, unforced edge bits, then the same chain
  // and target resolution for both.
  bool side_face(FaceResult& r, uint32_t w0, uint32_t w1, bool hole) {
    constexpr uint32_t kN = ForwardState::kNone;
    const FaceTruth* t = truth_;
    ForwardModels::Side& sm = m_.side[hole ? 0 : 1];
    io_.set_cost(kCostHoles);
    const uint32_t k = entropy::code_gamma(io_, sm.degree, t ? t->k - 3 : 0) + 3;
    if (k < 3 || k > (hole ? max_hole_ : max_polygon_)) return bad("face degree out of range");
    if (!hole && k == 4) return bad("a polygon record of degree 4");
    if (!hole && k == 3) return triangle(r, w0, w1);
    hole_vis.assign(k, 1);
    hole_bnd.assign(k, 0);
    uint8_t prev = 1;
    for (uint32_t i = 2; i < k; ++i) prev = hole_vis[i] = io_.bit(sm.vbit[prev], t && t->vis[i]);
    prev = 0;
    for (uint32_t i = 1; i < k; ++i) {
      if (!hole_vis[i] || !hole_vis[i + 1 == k ? 0 : i + 1]) continue;  // forced 0
      prev = hole_bnd[i] = io_.bit(sm.ebit[prev][hole_bnd[i - 1]], t && t->bnd[i]);
    }
    W_.assign(k, kN);
    tw_.assign(k, kN);
    W_[0] = w0, W_[1] = w1;
    // Chain from the w1 side: l1, l2, ... while on the boundary.
    uint32_t cand = s_.prev_boundary(g_);
    for (uint32_t i = 1; i < k && hole_bnd[i]; ++i) {
      if (!resolve_end(W_[i], cand, t ? t->twin[i] : kN, tw_[i])) return false;
      if (i + 1 < k) W_[i + 1] = s_.from(tw_[i]);
      cand = s_.prev_boundary(tw_[i]);
    }
    // Then from the w0 side: l{k-1}, l{k-2}, ... while on the boundary and unresolved.
    cand = s_.next_boundary(g_);
    for (uint32_t i = k - 1; i >= 1 && hole_bnd[i] && tw_[i] == kN; --i) {
      if (!resolve_start(W_[i + 1 == k ? 0 : i + 1], cand, t ? t->twin[i] : kN, tw_[i])) return false;
      if (W_[i] == kN) W_[i] = s_.to(tw_[i]);
      cand = s_.next_boundary(tw_[i]);
    }
    for (uint32_t i = 1; i < k; ++i) {
      if (!hole_bnd[i] || tw_[i] != kN) continue;
      if (!target(0, t ? t->twin[i] : kN, tw_[i])) return false;
      if (W_[i] == kN) W_[i] = s_.to(tw_[i]);
      if (i + 1 < k && W_[i + 1] == kN) W_[i + 1] = s_.from(tw_[i]);
    }
    for (uint32_t i = 2; i < k; ++i)
      if (hole_vis[i] && W_[i] == kN && !target(1, t ? t->vert[i] : kN, W_[i])) return false;
    for (uint32_t i = 2; i < k; ++i)
      if (!hole_vis[i]) W_[i] = s_.add_vertex();
    if (!check_and_attach(r, W_.data(), tw_.data(), k)) return false;
    r.k = k;
    return true;
  }

  // Every resolved twin must be a distinct boundary edge W[i+1] -> W[i]; the vertices must be
  // distinct. Then attach. Checked on both sides; only forged input fails here. Two equal
  // twins would end at two equal vertices, so distinct vertices make the twins distinct (a
  // search among the earlier twins was quadratic: 42 s at a forged or real 300,000-gon).
  // K: the degree when fixed (quads: loops the compiler unrolls), 0 for any k.
  template <uint32_t K = 0>
  bool check_and_attach(FaceResult& r, const uint32_t* W, const uint32_t* tw, uint32_t k_any) {
    const uint32_t k = K ? K : k_any;
    if (!s_.distinct(W, k)) return bad("face repeats a vertex");
    for (uint32_t i = 1; i < k; ++i) {
      const uint32_t x = tw[i];
      if (x == ForwardState::kNone) continue;
      if (x >= s_.half_edge_count() || x == g_ || s_.paired(x) ||
          s_.from(x) != W[i + 1 == k ? 0 : i + 1] || s_.to(x) != W[i])
        return bad("twin does not match the face");
    }
    r.base = s_.attach(g_, W, tw, k);
    if (r.base == ForwardState::kNone)
      return bad(s_.two_fans() ? "a vertex gets two fans" : "face does not fit the boundary");
    if constexpr (!Io::kEncoding)
      for (uint32_t i = 1; i < k; ++i) {
        const uint32_t a = W[i], b = W[i + 1 == k ? 0 : i + 1];
        if (tw[i] == ForwardState::kNone && a < vertices_before_ && b < vertices_before_)
          unverified_edges.emplace_back(a, b);
      }
    return true;
  }

 public:
  uint32_t max_hole_ = 3;     // set by the caller: the largest hole degree still possible
  uint32_t max_polygon_ = 3;  // ... and polygon degree
  uint32_t mask_ = 15;     // contexts in use: 1 d(w0), 2 d(w1), 4 d(w2)/d(w3), 8 bits so far
  bool two_way_ = false;   // format 6's header flag: targets also backward along the loop

 private:
  Io& io_;
  ForwardState& s_;
  ForwardModels& m_;
  const FaceTruth* truth_ = nullptr;
  const char* error_ = nullptr;
  uint32_t g_ = 0, d0_ = 0, d1_ = 0, vertices_before_ = 0;
  std::vector<uint32_t> W_, tw_;
};

}  // namespace quadzip::conn
