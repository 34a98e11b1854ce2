// The round-trip check of `quadzip verify` and the tests.
#pragma once

#include <optional>
#include <string>

#include "quadzip/quadzip.h"

namespace quadzip::io {

// Decoded face i must be input face face_order[i] read from its gate corner, the face sets
// must agree as oriented cyclic sequences, and decoded vertex i must be input vertex
// vertex_order[i]: bit for bit when tolerance is 0, else within `tolerance` on every
// coordinate. Returns the first difference, or nullopt; *max_error gets the largest deviation.
std::optional<std::string> compare_roundtrip(const Mesh& original, const Mesh& decoded,
                                             const EncodeReport& report, double tolerance = 0,
                                             double* max_error = nullptr);

}  // namespace quadzip::io
