// Cutting a large mesh into parts for a chunked stream (docs/ALGORITHM.md, "Parts"): regions
// of about a fixed number of faces grown over shared edges, the next face always one with the
// most edges on the region so far (so notches fill first and borders stay smooth), each new
// region seeded beside the ones before it. Regions come one at a time, so that coding the
// first parts can start while the rest grow.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::chunks {

class RegionGrower {
 public:
  static constexpr uint32_t kNone = 0xffffffffu;
  // The mesh must outlive the grower. ok() is false if a corner names no vertex (the whole
  // mesh's coder then names the problem). threads: for finding edge neighbours (0: all cores);
  // the regions are the same for every count.
  RegionGrower(const Mesh& mesh, uint32_t part_faces, unsigned threads = 1);
  bool ok() const { return ok_; }
  // Grows the next region; false once every face has one (a mesh without faces gets one
  // empty region, for its vertices).
  bool grow();
  uint32_t count() const { return uint32_t(start_.size() - 1); }
  bool finished() const { return finished_; }
  // A grown region's faces in the order they were taken. Stable while later regions grow.
  std::span<const uint32_t> faces(uint32_t region) const {
    return {faces_.data() + start_[region], faces_.data() + start_[region + 1]};
  }
  // Per input vertex: the first region with a face on it (set once that region is grown;
  // kNone before, and for vertices no face uses).
  uint32_t owner(uint32_t v) const { return owner_[v]; }
  // Vertices no face uses (known once finished()): they belong to the last region.
  const std::vector<uint32_t>& isolated() const { return isolated_; }

 private:
  uint32_t next_seed();
  const Mesh& mesh_;
  uint32_t part_faces_;
  bool ok_ = true, finished_ = false;
  std::unique_ptr<uint32_t[]> across_;  // per corner: the face across its edge, or kNone
  struct FaceState {
    uint32_t region = kNone;
    uint8_t touching = 0;          // edges shared with the growing region
  };
  std::vector<FaceState> state_;
  std::vector<uint32_t> faces_, start_{0}, owner_, isolated_;
  size_t frontier_at_ = 0;         // faces_[frontier_at_..] may still have free neighbours
  uint32_t lowest_ = 0, assigned_ = 0;
  std::vector<uint32_t> bucket_[4], touched_;
};

}  // namespace quadzip::chunks
