// The decoded mesh's topology as the geometry coder sees it: faces in decoder order over decoder
// vertex ids, and each vertex's faces in that order (a CSR array). Encoder and decoder build the
// same one, so predictions on both sides read the same neighbours.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace quadzip::geom {

class Topology {
 public:
  // corners: 4 per quad, in decoder face order, decoder vertex ids < vertex_count.
  Topology(uint32_t vertex_count, std::span<const uint32_t> corners) : corners_(corners) {
    start_.assign(vertex_count + 1, 0);
    for (uint32_t v : corners) ++start_[v + 1];
    for (uint32_t v = 0; v < vertex_count; ++v) start_[v + 1] += start_[v];
    faces_.resize(corners.size());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t c = 0; c < corners.size(); ++c) faces_[fill[corners[c]]++] = c;  // corner ids
  }
  uint32_t vertex_count() const { return static_cast<uint32_t>(start_.size() - 1); }
  // The corners at vertex v (corner id = 4 * face + position), in face order.
  std::span<const uint32_t> corners_of(uint32_t v) const {
    return {faces_.data() + start_[v], start_[v + 1] - start_[v]};
  }
  uint32_t at(uint32_t corner) const { return corners_[corner]; }
  static uint32_t next(uint32_t corner) { return (corner & ~3u) | ((corner + 1) & 3u); }
  static uint32_t prev(uint32_t corner) { return (corner & ~3u) | ((corner + 3) & 3u); }
  static uint32_t opposite(uint32_t corner) { return corner ^ 2u; }
  // The corner of the face containing directed edge a -> b that sits at a, if any.
  bool find_edge(uint32_t a, uint32_t b, uint32_t& corner) const {
    for (uint32_t c : corners_of(a))
      if (at(next(c)) == b) return corner = c, true;
    return false;
  }

 private:
  std::span<const uint32_t> corners_;
  std::vector<uint32_t> start_, faces_;
};

}  // namespace quadzip::geom
