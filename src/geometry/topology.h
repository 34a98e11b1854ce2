// The decoded mesh's topology as the geometry coder sees it: faces in decoder order over decoder
// vertex ids, and each vertex's corners in face order (a CSR array). Encoder and decoder build
// the same one, so predictions on both sides read the same neighbours. Pure-quad meshes keep
// the thesis's arithmetic (corner c of quad c / 4); mixed meshes use face offsets.
#pragma once

#include <cstdint>
#include <cstddef>
#include <span>
#include <vector>

#include "core/poles.h"

namespace quadzip::geom {

// The predictor's inner loops call these per corner: always inlined (GCC otherwise gives up on
// some of them inside the templated predictor, 15 % more instructions per vertex).
#define QZ_HOT_INLINE [[gnu::always_inline]] inline

// Which corners corners_of() lists. kAll: every corner of every vertex. kPredictor: what the
// position predictor (predict.h) reads, in well under half the memory. A vertex that is the
// only largest vertex id of some quad keeps just those quads' corners: the only parallelograms
// that predict it (its other quads contain a later vertex). Of the others, one whose
// across-gate prediction succeeds keeps its first corner and the face beyond its first quad's
// gate (gate_corner(); whether it succeeds depends on the topology alone); the rest keep all,
// and so does every vertex of a face that is not a quad (triangles look across their far edge).
enum class CornerLists : uint8_t { kAll, kPredictor };

// The coders' choice for `corners` corners (either gives the same predictions): the predictor's
// lists from 2^18 corners (65,536 quads, 2.3 MB of mesh arrays) up, where memory counts; all of
// them below, where they are built in half the passes (a decode runs about 8 % more
// instructions with the predictor's) and take under 3 MB.
// Fuzzing builds take the predictor's lists always: the intricate path is the one to put under
// hostile input (their equivalence is Topology.PredictorCornerListsPredictAsAllLists's job).
#ifdef QZ_SMALL_DECODER
inline constexpr size_t kPredictorListsFrom = size_t{1} << 22;
#else
inline constexpr size_t kPredictorListsFrom = size_t{1} << 18;
#endif
inline CornerLists corner_lists_for_size(size_t corners) {
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  (void)corners;
  return CornerLists::kPredictor;
#else
  return corners >= kPredictorListsFrom ? CornerLists::kPredictor : CornerLists::kAll;
#endif
}

class Topology {
 public:
  // corners: all faces' vertex ids in decoder order; offsets: face starts plus the end (empty
  // when every face is a quad). complete_too (kPredictor): vertices whose corner lists must
  // be complete besides the predictor's (those check_edges() looks at).
  Topology(uint32_t vertex_count, std::span<const uint32_t> corners, std::span<const uint32_t> offsets = {},
           CornerLists lists = CornerLists::kAll, std::span<const uint32_t> complete_too = {});
  // Rebuilds a kPredictor topology with every corner list, freeing the predictor's first (so
  // the two never coexist); for the encoder's mirror pass, which decides late.
  void complete_all_lists() {
    if (lists() == CornerLists::kAll) return;
    const uint32_t nv = nv_;
    const auto corners = corners_, offsets = offsets_, twins = twins_, anchors = anchors_;
    *this = Topology(nv, {});  // an empty one: every array freed
    *this = Topology(nv, corners, offsets);
    twins_ = twins, anchors_ = anchors;
  }
  CornerLists lists() const { return complete_.empty() ? CornerLists::kAll : CornerLists::kPredictor; }
  uint32_t vertex_count() const { return nv_; }  // declared, isolated vertices included
  uint32_t referenced_count() const { return static_cast<uint32_t>(start_.size() - 1); }
  uint32_t face_count() const {
    return quads_ ? uint32_t(corners_.size() / 4) : uint32_t(offsets_.size() - 1);
  }
  // The corners at vertex v in face order: all of them, or the predictor's (see CornerLists).
  QZ_HOT_INLINE std::span<const uint32_t> corners_of(uint32_t v) const {
    if (v >= referenced_count()) return {};
    const uint32_t end = start_[v + 1] - (gated_.empty() ? 0 : has_bit(gated_, v));  // minus the gate corner
    return {at_vertex_.data() + start_[v], end - start_[v]};
  }
  QZ_HOT_INLINE uint32_t at(uint32_t corner) const { return corners_[corner]; }
  QZ_HOT_INLINE uint32_t face_begin(uint32_t f) const { return quads_ ? 4 * f : triangles_ ? 3 * f : offsets_[f]; }
  QZ_HOT_INLINE uint32_t face_end(uint32_t f) const { return quads_ ? 4 * f + 4 : triangles_ ? 3 * f + 3 : offsets_[f + 1]; }
  QZ_HOT_INLINE uint32_t face(uint32_t corner) const {
    return quads_ ? corner >> 2 : triangles_ ? corner / 3 : face_of_[corner];
  }
  QZ_HOT_INLINE uint32_t degree(uint32_t corner) const {
    const uint32_t f = face(corner);
    return face_end(f) - face_begin(f);
  }
  QZ_HOT_INLINE uint32_t next(uint32_t c) const {
    if (quads_) return (c & ~3u) | ((c + 1) & 3u);
    if (triangles_) return c % 3 == 2 ? c - 2 : c + 1;
    const uint32_t f = face_of_[c];
    return c + 1 == offsets_[f + 1] ? offsets_[f] : c + 1;
  }
  QZ_HOT_INLINE uint32_t prev(uint32_t c) const {
    if (quads_) return (c & ~3u) | ((c + 3) & 3u);
    if (triangles_) return c % 3 == 0 ? c + 2 : c - 1;
    const uint32_t f = face_of_[c];
    return c == offsets_[f] ? offsets_[f + 1] - 1 : c - 1;
  }
  size_t listed_corners() const { return at_vertex_.size(); }  // the lists' total length
  std::span<const uint32_t> face_corners() const { return corners_; }  // as constructed
  std::span<const uint32_t> face_offsets() const { return offsets_; }
  // Whether corners_of(v) lists every corner at v.
  QZ_HOT_INLINE bool complete(uint32_t v) const {
    return complete_.empty() || (v < referenced_count() && has_bit(complete_, v));
  }
  // For the predictor's fallback at vertex r whose first face is a quad (w0, w1, ...) with r at
  // position 2 or 3: the corner at w1 of the face containing w1 -> w0. kPredictor answers only
  // where that prediction succeeds (else r's list is complete for the next fallback).
  bool gate_corner(uint32_t r, uint32_t w1, uint32_t w0, uint32_t& corner) const {
    if (complete_.empty()) return find_edge(w1, w0, corner);
    if (r >= referenced_count() || !has_bit(gated_, r)) return false;
    return corner = at_vertex_[start_[r + 1] - 1], true;
  }
  // Every half-edge's twin (per corner c: where the twin of c -> next(c) starts, kNone on a
  // border), if the caller has them (the forward decoder's, kept alive by the caller): the
  // predictor's step 2 then finds the triangle across an edge without a search.
  void set_twins(std::span<const uint32_t> twins) { twins_ = twins.size() == corners_.size() ? twins : std::span<const uint32_t>(); }
  bool has_twins() const { return !twins_.empty(); }
  // Encoder only: per isolated vertex r (r >= referenced_count()), in order, the referenced
  // vertex that predicts it (non-decreasing; FORMAT.md 6.1 step 0), kept alive by the caller.
  void set_anchors(std::span<const uint32_t> anchors) { anchors_ = anchors; }
  std::span<const uint32_t> anchors() const { return anchors_; }
  QZ_HOT_INLINE uint32_t twin(uint32_t c) const { return twins_[c]; }
  // The corner of the face containing directed edge a -> b that sits at a, if any; a's corner
  // list must be complete.
  bool find_edge(uint32_t a, uint32_t b, uint32_t& corner) const {
    const std::span<const uint32_t> list = corners_of(a);
    if (list.size() > core::kPoleEntries) return find_edge_at_pole(a, b, corner);
    for (uint32_t c : list)
      if (at(next(c)) == b) return corner = c, true;
    return false;
  }

 private:
  // A fallback vertex's across-gate question (predict.h): r at corner c of its first face, a
  // quad whose gate is w0 -> w1; gate: the answer, the corner at w1 of the face with w1 -> w0.
  static constexpr uint32_t kNoGate = UINT32_MAX;
  struct GateQuestion {
    uint32_t r, c, w0, w1, gate = kNoGate;
  };
  void answer_gate_questions(std::vector<GateQuestion>& questions, uint32_t referenced) const;
  // A vertex of more than core::kPoleEntries listed corners is a pole: find_edge() searches its
  // corners sorted by the next corner's vertex, then by their place in the list (so the first
  // in face order still answers), where a scan made 100,000 copies of one triangle take 14 s
  // to code or decode.
  void index_poles();
  bool find_edge_at_pole(uint32_t a, uint32_t b, uint32_t& corner) const;
  std::vector<uint32_t> poles_, pole_start_;  // the poles, ascending; their ranges in pole_edges_
  std::vector<uint64_t> pole_edges_;          // per pole corner: next vertex << 32 | place in the list
  std::span<const uint32_t> corners_, offsets_, twins_, anchors_;
  bool quads_;
  // Every face a triangle: corners in threes, so no face_of_ array (a triangle mesh's predictor
  // and check read a corner's face, next and previous per step; from the array that was a
  // random load each).
  bool triangles_ = false;
  uint32_t nv_ = 0;
  std::vector<uint32_t> face_of_, start_, at_vertex_;
  static bool has_bit(const std::vector<uint64_t>& bits, uint32_t v) { return (bits[v >> 6] >> (v & 63)) & 1; }
  // kPredictor, one bit per vertex (both empty for kAll): the list is complete; the list ends
  // with the gate corner (not one of v's corners).
  std::vector<uint64_t> complete_, gated_;
};

}  // namespace quadzip::geom
