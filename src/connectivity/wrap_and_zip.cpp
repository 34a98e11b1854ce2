// Wrap&Zip decoder: thesis 4.4-4.5 as made precise by design/connectivity.md section 5.
//
// Each opcode attaches one face to the popped gate (the "wrap"); new vertices are real,
// already visited ones are dummy nodes of a union-find. Free edges point along the winding
// (FWD), edges matched to the boundary against it (BWD), so two adjacent boundary edges
// pointing away from their common vertex are copies of one mesh edge and are zipped at once.
// Handle records glue an edge to a pending gate before any zip (section 5.3). Every step here
// must match the encoder exactly.
#include "connectivity/wrap_and_zip.h"

#include <algorithm>
#include <string>

#include "connectivity/opcodes.h"
#include "core/status.h"

namespace quadzip::conn {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

enum State : uint8_t { kDead, kGate, kFwd, kBwd, kHandle, kSkip };

class WrapZip {
 public:
  explicit WrapZip(const ConnectivityCode& c) : c_(c) {}

  Result<std::vector<uint32_t>> run();

 private:
  bool fail(std::string msg) {
    if (error_.empty()) error_ = std::move(msg);
    return false;
  }
  uint32_t find(uint32_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  // Identifies two nodes; the real one stays the root. Two distinct real vertices are a
  // corrupt stream.
  bool unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a == b) return true;
    if (real_[a] != kNone && real_[b] != kNone) return fail("zip would merge two vertices");
    if (real_[a] != kNone) parent_[b] = a; else parent_[a] = b;
    return true;
  }
  uint32_t new_node(bool real) {
    parent_.push_back(static_cast<uint32_t>(parent_.size()));
    real_.push_back(real ? nreal_++ : kNone);
    return parent_.back();
  }
  void link(uint32_t a, uint32_t b) { bnext_[a] = b, bprev_[b] = a; }
  void kill(uint32_t e) { state_[e] = kDead, --alive_; }
  uint32_t new_face(const uint32_t* nodes, uint32_t k, bool hole) {
    const uint32_t b = static_cast<uint32_t>(from_.size());
    for (uint32_t i = 0; i < k; ++i) {
      from_.push_back(nodes[i]);
      to_.push_back(nodes[i + 1 == k ? 0 : i + 1]);
      state_.push_back(kDead);
      bnext_.push_back(kNone);
      bprev_.push_back(kNone);
    }
    face_base_.push_back(b);
    face_hole_.push_back(hole);
    return b;
  }
  bool zip_chain(uint32_t e);
  bool glue(uint32_t e1, uint32_t e2);
  bool attach(uint32_t gate, uint32_t face);

  const ConnectivityCode& c_;
  std::vector<uint32_t> from_, to_, bnext_, bprev_;  // per half-edge
  std::vector<uint8_t> state_;
  std::vector<uint32_t> parent_, real_;              // per node
  std::vector<uint32_t> face_base_;                  // per face, plus a sentinel at the end
  std::vector<uint8_t> face_hole_;
  std::vector<uint32_t> stack_, nodes_, junctions_;
  std::vector<uint8_t> visited_, boundary_;
  std::vector<std::pair<uint32_t, uint32_t>> glues_;
  uint32_t nreal_ = 0;
  uint64_t alive_ = 0;      // live boundary half-edges
  size_t op_ = 0, hole_op_ = 0, hole_bit_ = 0, handle_ = 0;
  std::string error_;
};

bool WrapZip::zip_chain(uint32_t e) {
  for (;;) {
    if (state_[e] != kBwd) return true;
    const uint32_t n = bnext_[e];
    if (n == e || state_[n] != kFwd) return true;
    if (!unite(from_[e], to_[n])) return false;
    const uint32_t p = bprev_[e], q = bnext_[n];
    kill(e), kill(n);
    if (p == n) return true;  // the loop was exactly [e, n]
    link(p, q);
    e = p;
  }
}

bool WrapZip::glue(uint32_t e1, uint32_t e2) {
  if (!unite(from_[e1], to_[e2]) || !unite(to_[e1], from_[e2])) return false;
  const uint32_t p1 = bprev_[e1], n1 = bnext_[e1], p2 = bprev_[e2], n2 = bnext_[e2];
  kill(e1), kill(e2);
  if (n1 == e2 && n2 == e1) return true;  // the loop vanishes
  if (n1 == e2) {
    link(p1, n2);
    junctions_.push_back(p1);
  } else if (n2 == e1) {
    link(p2, n1);
    junctions_.push_back(p2);
  } else {
    if (p1 == e1 || p2 == e2) return fail("glue of a one-edge loop");
    link(p1, n2);  // splits one loop in two, or merges two loops
    link(p2, n1);
    junctions_.push_back(p1);
    junctions_.push_back(p2);
  }
  return true;
}

// Reads the next opcode and attaches its face to `gate`; `face` is its decoder face index.
bool WrapZip::attach(uint32_t gate, uint32_t face) {
  if (op_ >= c_.ops.size()) return fail("opcodes run out before the gate stack is empty");
  const uint8_t op = c_.ops[op_++];
  uint32_t k;
  if (op >= 1 && op <= 13) {
    const QuadCase& qc = kQuadCases[op];
    k = 4;
    visited_.assign({1, 1, uint8_t{qc.v2}, uint8_t{qc.v3}});
    boundary_.assign({0, uint8_t{qc.n}, uint8_t{qc.f}, uint8_t{qc.p}});
  } else if (op == kOpHole) {
    if (hole_op_ >= c_.hole_degrees.size()) return fail("HOLE record without degree");
    k = c_.hole_degrees[hole_op_++];
    if (k < 3 || c_.hole_bits.size() - hole_bit_ < 2ull * k - 3) return fail("bad HOLE record");
    visited_.assign(k, 1);
    boundary_.assign(k, 0);
    for (uint32_t i = 2; i < k; ++i) visited_[i] = c_.hole_bits[hole_bit_++];
    for (uint32_t i = 1; i < k; ++i) {
      boundary_[i] = c_.hole_bits[hole_bit_++];
      // A boundary edge needs two visited endpoints.
      if (boundary_[i] && !(visited_[i] && visited_[i + 1 == k ? 0 : i + 1]))
        return fail("inconsistent HOLE record");
    }
  } else {
    return fail("bad opcode " + std::to_string(op));
  }
  if (from_.size() + k > c_.quad_count * 8ull + 8) return fail("more half-edges than declared");

  const uint32_t v0 = to_[gate], v1 = from_[gate];
  if (find(v0) == find(v1)) return fail("degenerate gate");
  nodes_.assign({v0, v1});
  for (uint32_t i = 2; i < k; ++i) {
    if (!visited_[i] && nreal_ >= c_.vertex_count) return fail("more vertices than declared");
    nodes_.push_back(new_node(!visited_[i]));
  }
  const uint32_t p = bprev_[gate], q = bnext_[gate];
  if (q == gate) return fail("one-edge boundary loop");
  const uint32_t b = new_face(nodes_.data(), k, op == kOpHole);
  kill(gate);
  for (uint32_t i = 1; i + 1 < k; ++i) link(b + i, b + i + 1);
  link(p, b + 1);
  link(b + k - 1, q);
  alive_ += k - 1;
  for (uint32_t i = 1; i < k; ++i) state_[b + i] = boundary_[i] ? kBwd : kFwd;
  const size_t first_gate = stack_.size();
  for_each_run_gate(
      k, [&](uint32_t i) { return visited_[i] != 0; },
      [&](uint32_t i) { return boundary_[i] != 0; },
      [&](uint32_t i) {
        state_[b + i] = kGate;
        stack_.push_back(b + i);
      });

  // Handle records of this face: glue before any zip (design/connectivity.md 5.3).
  glues_.clear();
  while (handle_ < c_.handles.size() && c_.handles[handle_].face == face) {
    const HandleRecord& r = c_.handles[handle_++];
    if (r.local < 1 || r.local >= k || !boundary_[r.local] || state_[b + r.local] != kBwd)
      return fail("handle record on a non-boundary edge");
    if (r.gate_face >= face || r.gate_local >= face_base_[r.gate_face + 1] - face_base_[r.gate_face])
      return fail("handle record names an unknown gate");
    const uint32_t ge = face_base_[r.gate_face] + r.gate_local;
    if (state_[ge] != kGate) return fail("handle record partner is not a pending gate");
    state_[b + r.local] = kHandle;
    glues_.emplace_back(b + r.local, ge);
  }
  if (handle_ < c_.handles.size() && c_.handles[handle_].face < face)
    return fail("handle records out of order");
  junctions_.assign({p});
  for (uint32_t i = 1; i < k; ++i) junctions_.push_back(b + i);
  for (auto [e1, e2] : glues_) {
    if (state_[e2] != kGate) return fail("handle record partner used twice");
    if (!glue(e1, e2)) return false;
    state_[e2] = kSkip;  // stays on the stack; dropped when popped, where the encoder drops it
  }
  // Push the run-head gates in descending local index: reverse what for_each pushed.
  std::reverse(stack_.begin() + static_cast<ptrdiff_t>(first_gate), stack_.end());
  for (size_t i = 0; i < junctions_.size(); ++i)
    if (!zip_chain(junctions_[i])) return false;
  return true;
}

Result<std::vector<uint32_t>> WrapZip::run() {
  const uint64_t nfaces = uint64_t{c_.quad_count} + c_.hole_count;
  // Cheap global checks before any work (design/connectivity.md 8).
  if (c_.roots.size() > nfaces) return make_error(Error::kCorrupt, "more components than faces");
  if (c_.ops.size() != nfaces - c_.roots.size())
    return make_error(Error::kCorrupt, "opcode count does not match faces minus components");
  uint64_t holes = 0, hole_edges = 0, hole_bits = 0;
  for (const ComponentRoot& r : c_.roots) {
    if (r.hole ? r.degree < 3 : r.degree != 4)
      return make_error(Error::kCorrupt, "bad component root");
    if (r.hole) ++holes, hole_edges += r.degree;
  }
  uint64_t hole_ops = 0;
  for (uint8_t op : c_.ops) hole_ops += op == kOpHole;
  holes += hole_ops;
  for (uint32_t k : c_.hole_degrees) {
    if (k < 3) return make_error(Error::kCorrupt, "HOLE degree below 3");
    hole_edges += k, hole_bits += 2ull * k - 3;
  }
  if (holes != c_.hole_count || hole_ops != c_.hole_degrees.size() ||
      hole_bits != c_.hole_bits.size())
    return make_error(Error::kCorrupt, "hole records do not match the hole count");
  // Every hole half-edge twins a distinct border half-edge of a quad.
  if (hole_edges > 4ull * c_.quad_count)
    return make_error(Error::kCorrupt, "holes longer than the quads' border");

  const uint64_t half_edges = 4ull * c_.quad_count + hole_edges;
  from_.reserve(half_edges), to_.reserve(half_edges), bnext_.reserve(half_edges);
  bprev_.reserve(half_edges), state_.reserve(half_edges);
  parent_.reserve(half_edges), real_.reserve(half_edges);
  face_base_.reserve(nfaces + 1), face_hole_.reserve(nfaces);

  for (const ComponentRoot& r : c_.roots) {
    const uint32_t k = r.degree;
    if (nreal_ + uint64_t{k} > c_.vertex_count)
      return make_error(Error::kCorrupt, "more vertices than declared");
    if (from_.size() + k > half_edges) return make_error(Error::kCorrupt, "root too large");
    nodes_.clear();
    for (uint32_t i = 0; i < k; ++i) nodes_.push_back(new_node(true));
    const uint32_t b = new_face(nodes_.data(), k, r.hole);
    for (uint32_t i = 0; i < k; ++i) {
      link(b + i, b + (i + 1 == k ? 0 : i + 1));
      state_[b + i] = kFwd;
    }
    state_[b] = kGate;
    alive_ += k;
    stack_.push_back(b);
    while (!stack_.empty()) {
      const uint32_t g = stack_.back();
      stack_.pop_back();
      if (state_[g] == kSkip) continue;
      if (state_[g] != kGate) return make_error(Error::kCorrupt, "popped edge is not a gate");
      if (face_base_.size() >= nfaces) return make_error(Error::kCorrupt, "more faces than declared");
      if (!attach(g, static_cast<uint32_t>(face_base_.size())))
        return make_error(Error::kCorrupt, error_);
    }
    if (alive_ != 0)
      return make_error(Error::kCorrupt, "component not closed: " + std::to_string(alive_) +
                                             " boundary edges left");
  }
  if (op_ != c_.ops.size()) return make_error(Error::kCorrupt, "unused opcodes");
  if (handle_ != c_.handles.size()) return make_error(Error::kCorrupt, "unused handle records");
  if (face_base_.size() != nfaces) return make_error(Error::kCorrupt, "face count mismatch");

  std::vector<uint32_t> corners;
  corners.reserve(4ull * c_.quad_count);
  for (size_t f = 0; f < face_base_.size(); ++f) {
    if (face_hole_[f]) continue;
    for (uint32_t i = 0; i < 4; ++i) {
      const uint32_t v = real_[find(from_[face_base_[f] + i])];
      if (v == kNone) return make_error(Error::kCorrupt, "unresolved dummy vertex");
      corners.push_back(v);
    }
  }
  if (corners.size() != 4ull * c_.quad_count)
    return make_error(Error::kCorrupt, "quad count mismatch");
  return corners;
}

}  // namespace

Result<std::vector<uint32_t>> decode_wrap_and_zip(const ConnectivityCode& code) {
  return WrapZip(code).run();
}

}  // namespace quadzip::conn
