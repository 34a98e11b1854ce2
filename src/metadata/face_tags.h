// The OBJ metadata section (docs/FORMAT.md section 9, minor version 3): `mtllib` lines and,
// per face, which object / group / material / smoothing group it belongs to. Faces come back
// in the decoder's order, so the per-face tag is coded in that order: usually the tag of the
// neighbour face it was reached from, else the previous face's, else an index.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::meta {

bool has_metadata(const Mesh& m);
// Sizes and indices; the message names the first bad face.
std::optional<Status> check_metadata(const Mesh& m);

// Section bytes. face_order: decoded face i is input face face_order[i].first; corner_vertex
// and face_offsets: the decoded faces (for the neighbour guesses).
std::vector<uint8_t> encode_metadata(const Mesh& mesh, std::span<const std::pair<uint32_t, uint32_t>> face_order,
                                     std::span<const uint32_t> corner_vertex, std::span<const uint32_t> face_offsets);

// Adds the metadata to a decoded mesh. Safe on hostile input.
std::optional<Status> decode_metadata(std::span<const uint8_t> section, Mesh& mesh);

}  // namespace quadzip::meta
