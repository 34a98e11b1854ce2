// The Edge Table of thesis 4.2.1 (a corner table for quads), extended with virtual hole
// faces (design/connectivity.md 1.1 and 6).
//
// Half-edge h of quad q is 4q + i, so h.q = h / 4 and next/prev/facing are arithmetic on the
// low two bits, as in the thesis. Each border loop becomes one virtual hole face whose
// half-edges are appended after the quads' and twin the border half-edges; after that every
// half-edge has a twin and the capped surface is closed. Arrays: E (start vertex of each
// half-edge), O (twin). The thesis's G (positions) stays in the Mesh; the codec never reads it.
#pragma once

#include <cstdint>
#include <vector>

#include "quadzip/quadzip.h"

namespace quadzip::conn {

// Typed ids: a raw index with a type, so a face can never be passed where a half-edge goes.
template <class Tag>
struct Id {
  uint32_t v = kInvalid;
  static constexpr uint32_t kInvalid = 0xffffffffu;
  constexpr Id() = default;
  constexpr explicit Id(uint32_t value) : v(value) {}
  constexpr bool valid() const { return v != kInvalid; }
  friend constexpr bool operator==(Id a, Id b) { return a.v == b.v; }
};
using VertexId = Id<struct VertexTag>;
using FaceId = Id<struct FaceTag>;      // quads 0..Q-1, then hole faces Q..Q+H-1
using HalfEdgeId = Id<struct HalfTag>;  // 4q+i for quads, then hole half-edges

class EdgeTable {
 public:
  uint32_t vertex_count() const { return nv_; }
  uint32_t quad_count() const { return nq_; }
  uint32_t hole_count() const { return static_cast<uint32_t>(hole_start_.size()) - 1; }
  uint32_t face_count() const { return nq_ + hole_count(); }
  uint32_t half_edge_count() const { return static_cast<uint32_t>(E_.size()); }

  bool is_hole(FaceId f) const { return f.v >= nq_; }
  VertexId start(HalfEdgeId h) const { return VertexId(E_[h.v]); }      // h.e
  HalfEdgeId twin(HalfEdgeId h) const { return HalfEdgeId(O_[h.v]); }    // h.o
  FaceId face(HalfEdgeId h) const {                                      // h.q
    return h.v < 4 * nq_ ? FaceId(h.v >> 2) : FaceId(nq_ + hole_of_[h.v - 4 * nq_]);
  }
  HalfEdgeId face_start(FaceId f) const {
    return HalfEdgeId(f.v < nq_ ? 4 * f.v : hole_start_[f.v - nq_]);
  }
  uint32_t face_degree(FaceId f) const {
    return f.v < nq_ ? 4 : hole_start_[f.v - nq_ + 1] - hole_start_[f.v - nq_];
  }
  HalfEdgeId next(HalfEdgeId h) const {                                  // h.n
    if (h.v < 4 * nq_) return HalfEdgeId((h.v & ~3u) | ((h.v + 1) & 3u));
    uint32_t f = hole_of_[h.v - 4 * nq_];
    return HalfEdgeId(h.v + 1 == hole_start_[f + 1] ? hole_start_[f] : h.v + 1);
  }
  HalfEdgeId prev(HalfEdgeId h) const {                                  // h.p
    if (h.v < 4 * nq_) return HalfEdgeId((h.v & ~3u) | ((h.v + 3) & 3u));
    uint32_t f = hole_of_[h.v - 4 * nq_];
    return HalfEdgeId(h.v == hole_start_[f] ? hole_start_[f + 1] - 1 : h.v - 1);
  }

 private:
  friend Result<EdgeTable> build_edge_table(const Mesh& mesh);
  uint32_t nv_ = 0, nq_ = 0;
  std::vector<uint32_t> E_, O_;
  std::vector<uint32_t> hole_start_{0};   // absolute half-edge offsets, hole_count()+1 entries
  std::vector<uint32_t> hole_of_;        // hole index of each hole half-edge
};

// Builds the table in linear time and checks everything the codec requires: pure quads,
// indices in range, no repeated vertex in a face, every directed edge at most once (so no
// non-manifold or inconsistently oriented edge), border loops that do not pinch, and one
// corner fan per vertex. The first failure is returned with the face, edge or vertex named
// (1-based, as in OBJ); Status::message says what the user can do.
Result<EdgeTable> build_edge_table(const Mesh& mesh);

// One root face per connected component (hole faces included), components ordered by their
// smallest face: the first hole face of a component with a border, else its first quad.
std::vector<uint32_t> conquest_roots(const EdgeTable& table);

}  // namespace quadzip::conn
