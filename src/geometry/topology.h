// The decoded mesh's topology as the geometry coder sees it: faces in decoder order over decoder
// vertex ids, and each vertex's corners in face order (a CSR array). Encoder and decoder build
// the same one, so predictions on both sides read the same neighbours. Pure-quad meshes keep
// the thesis's arithmetic (corner c of quad c / 4); mixed meshes use face offsets.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace quadzip::geom {

// The predictor's inner loops call these per corner: always inlined (GCC otherwise gives up on
// some of them inside the templated predictor, 15 % more instructions per vertex).
#define QZ_HOT_INLINE [[gnu::always_inline]] inline

class Topology {
 public:
  // corners: all faces' vertex ids in decoder order; offsets: face starts plus the end (empty
  // when every face is a quad).
  Topology(uint32_t vertex_count, std::span<const uint32_t> corners,
           std::span<const uint32_t> offsets = {})
      : corners_(corners), offsets_(offsets), quads_(offsets.empty()) {
    if (!quads_) {
      face_of_.resize(corners.size());
      for (uint32_t f = 0; f + 1 < offsets.size(); ++f)
        for (uint32_t c = offsets[f]; c < offsets[f + 1]; ++c) face_of_[c] = f;
    }
    // Sized by the vertices the faces reference, not by the declared count: a forged stream's
    // vertex count is not backed by data (vertices past the last referenced one are isolated).
    nv_ = vertex_count;
    uint32_t referenced = 0;
    for (uint32_t v : corners) referenced = v + 1 > referenced ? v + 1 : referenced;
    start_.assign(referenced + 1, 0);
    for (uint32_t v : corners) ++start_[v + 1];
    for (uint32_t v = 0; v < referenced; ++v) start_[v + 1] += start_[v];
    at_vertex_.resize(corners.size());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t c = 0; c < corners.size(); ++c) at_vertex_[fill[corners[c]]++] = c;
  }
  uint32_t vertex_count() const { return nv_; }  // declared, isolated vertices included
  uint32_t referenced_count() const { return static_cast<uint32_t>(start_.size() - 1); }
  uint32_t face_count() const {
    return quads_ ? uint32_t(corners_.size() / 4) : uint32_t(offsets_.size() - 1);
  }
  // The corners at vertex v, in face order.
  QZ_HOT_INLINE std::span<const uint32_t> corners_of(uint32_t v) const {
    if (v >= referenced_count()) return {};
    return {at_vertex_.data() + start_[v], start_[v + 1] - start_[v]};
  }
  QZ_HOT_INLINE uint32_t at(uint32_t corner) const { return corners_[corner]; }
  QZ_HOT_INLINE uint32_t face_begin(uint32_t f) const { return quads_ ? 4 * f : offsets_[f]; }
  QZ_HOT_INLINE uint32_t face_end(uint32_t f) const { return quads_ ? 4 * f + 4 : offsets_[f + 1]; }
  QZ_HOT_INLINE uint32_t face(uint32_t corner) const { return quads_ ? corner >> 2 : face_of_[corner]; }
  QZ_HOT_INLINE uint32_t degree(uint32_t corner) const {
    const uint32_t f = face(corner);
    return face_end(f) - face_begin(f);
  }
  QZ_HOT_INLINE uint32_t next(uint32_t c) const {
    if (quads_) return (c & ~3u) | ((c + 1) & 3u);
    const uint32_t f = face_of_[c];
    return c + 1 == offsets_[f + 1] ? offsets_[f] : c + 1;
  }
  QZ_HOT_INLINE uint32_t prev(uint32_t c) const {
    if (quads_) return (c & ~3u) | ((c + 3) & 3u);
    const uint32_t f = face_of_[c];
    return c == offsets_[f] ? offsets_[f + 1] - 1 : c - 1;
  }
  // The corner of the face containing directed edge a -> b that sits at a, if any.
  bool find_edge(uint32_t a, uint32_t b, uint32_t& corner) const {
    for (uint32_t c : corners_of(a))
      if (at(next(c)) == b) return corner = c, true;
    return false;
  }

 private:
  std::span<const uint32_t> corners_, offsets_;
  bool quads_;
  uint32_t nv_ = 0;
  std::vector<uint32_t> face_of_, start_, at_vertex_;
};

}  // namespace quadzip::geom
