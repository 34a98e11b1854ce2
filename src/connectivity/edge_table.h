// The Edge Table of thesis 4.2.1 (a corner table for quads), extended with faces of other
// degrees and virtual hole faces (design/connectivity.md 1.1 and 6).
//
// Half-edge h of quad q is 4q + i, so h.q = h / 4 and next/prev/facing are arithmetic on the
// low two bits, as in the thesis: the common case stays the fast one. Faces of other degrees
// follow with an offset table, then one virtual hole face per border loop, whose half-edges
// twin the border half-edges; after that every half-edge has a twin and the capped surface is
// closed. Arrays: E (start vertex of each
// half-edge), O (twin). The thesis's G (positions) stays in the Mesh; the codec never reads it.
// When the input's quads come first (always for pure-quad meshes), the real faces' part of E is
// the mesh's own index array, which the encoder lets the table read in place (borrow).
#pragma once

#include <cstdint>
#include <vector>

#include "quadzip/types.h"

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
  // Movable, not copyable: the E pointer may point into the table's own storage.
  EdgeTable() = default;
  EdgeTable(EdgeTable&&) = default;
  EdgeTable& operator=(EdgeTable&&) = default;
  EdgeTable(const EdgeTable&) = delete;
  EdgeTable& operator=(const EdgeTable&) = delete;

  uint32_t vertex_count() const { return nv_; }
  uint32_t quad_count() const { return nq_; }
  uint32_t polygon_count() const { return np_; }  // real faces of degree != 4
  uint32_t hole_count() const { return static_cast<uint32_t>(side_start_.size()) - 1 - np_; }
  uint32_t face_count() const { return nq_ + static_cast<uint32_t>(side_start_.size()) - 1; }
  uint32_t half_edge_count() const { return nreal_ + static_cast<uint32_t>(hole_E_.size()); }

  // Faces: quads 0..Q-1 (the thesis's 4q layout), then polygons, then virtual hole faces.
  bool is_hole(FaceId f) const { return f.v >= nq_ + np_; }
  bool is_polygon(FaceId f) const { return f.v >= nq_ && f.v < nq_ + np_; }
  // The input face a real face came from.
  uint32_t input_face(FaceId f) const {
    if (f.v < nq_) return quad_input_.empty() ? f.v : quad_input_[f.v];  // empty: the identity
    return poly_input_[f.v - nq_];
  }
  VertexId start(HalfEdgeId h) const {                                   // h.e
    return VertexId(h.v < nreal_ ? real_E_[h.v] : hole_E_[h.v - nreal_]);
  }
  HalfEdgeId twin(HalfEdgeId h) const { return HalfEdgeId(O_[h.v]); }    // h.o
  FaceId face(HalfEdgeId h) const {                                      // h.q
    return h.v < 4 * nq_ ? FaceId(h.v >> 2) : FaceId(nq_ + side_of_[h.v - 4 * nq_]);
  }
  HalfEdgeId face_start(FaceId f) const {
    return HalfEdgeId(f.v < nq_ ? 4 * f.v : side_start_[f.v - nq_]);
  }
  uint32_t face_degree(FaceId f) const {
    return f.v < nq_ ? 4 : side_start_[f.v - nq_ + 1] - side_start_[f.v - nq_];
  }
  HalfEdgeId next(HalfEdgeId h) const {                                  // h.n
    if (h.v < 4 * nq_) return HalfEdgeId((h.v & ~3u) | ((h.v + 1) & 3u));
    const uint32_t f = side_of_[h.v - 4 * nq_];
    return HalfEdgeId(h.v + 1 == side_start_[f + 1] ? side_start_[f] : h.v + 1);
  }
  HalfEdgeId prev(HalfEdgeId h) const {                                  // h.p
    if (h.v < 4 * nq_) return HalfEdgeId((h.v & ~3u) | ((h.v + 3) & 3u));
    const uint32_t f = side_of_[h.v - 4 * nq_];
    return HalfEdgeId(h.v == side_start_[f] ? side_start_[f + 1] - 1 : h.v - 1);
  }

 private:
  friend Result<EdgeTable> build_table(const Mesh& mesh, bool check_fans, bool borrow);
  uint32_t nv_ = 0, nq_ = 0, np_ = 0, nreal_ = 0;
  const uint32_t* real_E_ = nullptr;  // E of the real faces: own_E_ or the mesh's face_indices
  std::vector<uint32_t> own_E_, hole_E_, O_;
  std::vector<uint32_t> side_start_{0};  // absolute half-edge offsets of polygons then holes
  std::vector<uint32_t> side_of_;        // side face of each half-edge past the quads
  std::vector<uint32_t> quad_input_, poly_input_;
};

// Builds the table in linear time and checks everything the codec requires: faces of at least
// three corners, indices in range, no repeated vertex in a face, every directed edge at most once (so no
// non-manifold or inconsistently oriented edge), border loops that do not pinch, and one
// corner fan per vertex. The first failure is returned with the face, edge or vertex named
// (1-based, as in OBJ), with Status::hint saying what the user can do. borrow: the table may
// read mesh.face_indices in place instead of copying them (16 bytes per quad less), so the mesh
// must outlive it and stay unchanged.
Result<EdgeTable> build_edge_table(const Mesh& mesh, bool borrow = false);

// One root face per connected component (hole faces included), components ordered by their
// smallest face: the first hole face of a component with a border, else its first quad.
std::vector<uint32_t> conquest_roots(const EdgeTable& table);

}  // namespace quadzip::conn
