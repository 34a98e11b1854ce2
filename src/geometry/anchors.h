// Anchors for a mesh's isolated vertices (FORMAT.md 6.1 step 0): the encoder's choice of the
// referenced vertex that predicts each vertex no face uses. Scans keep such points (bunny:
// 1,113 of 35,947), near the surface and far from each other: the previous vertex predicts
// them badly, their nearest mesh vertex well.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace quadzip::geom {

struct Anchoring {
  std::vector<uint32_t> order;    // the isolated vertices (as index - referenced) sorted by anchor
  std::vector<uint32_t> anchors;  // their anchors in that order (non-decreasing)
};

// positions: 3 floats per vertex in coding order, vertices [0, referenced) referenced by
// faces, the rest isolated. Empty if anchors would not pay (an estimate of the residuals'
// and gaps' bits against each vertex predicted by the one before), or nothing is isolated.
Anchoring anchor_isolated(std::span<const float> positions, uint32_t referenced);

}  // namespace quadzip::geom
