// The face list (docs/FORMAT.md 14, section id 6): a mesh's faces exactly as given, in their
// order and over the input's own vertex ids, for soups whose manifold pieces plus repair edits
// would cost more (tetrahedra written as quads, heavily non-manifold exports). Each corner is
// predicted from the same corner `lag` faces back plus that corner's last step, which regular
// generated soups repeat: a hit is one adaptive bit, a miss the step from it, Elias-gamma coded.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::conn {

struct FaceList {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> corners, offsets{0};
};

// The section for `mesh`'s faces (its vertex count leads it), with the lag (1..16) that
// seems cheapest on the first 8,192 faces. Vertex ids must be below 2^31.
std::vector<uint8_t> encode_face_list(const Mesh& mesh);

// Safe on untrusted input: ids below the vertex count, sizes backed by the data.
Result<FaceList> decode_face_list(std::span<const uint8_t> section);

}  // namespace quadzip::conn
