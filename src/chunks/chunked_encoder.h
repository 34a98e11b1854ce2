// The chunked stream's encoder (docs/ALGORITHM.md, "Parts"): the mesh cut into parts
// (partition.h), each part coded on its own by the polygon coder, in parallel, its border
// vertices owned by the first part that has them and coded elsewhere as copies at their
// predictions, which the parts section (stitch.h) names.
#pragma once

#include "quadzip/quadzip.h"
#include "stream/polygon_encoder.h"

namespace quadzip::chunks {

// Format 12, the polygon method, and more than 2 * options.part_faces faces.
bool wants_parts(const Mesh& mesh, const EncodeOptions& options);

// Fails where a part cannot be coded (messy input, or the forward coder's rare fallback); the
// caller then codes the mesh as one.
Result<stream::PolygonCode> code_chunked(const Mesh& mesh, const EncodeOptions& options,
                                         const stream::PolygonParams& params);

}  // namespace quadzip::chunks
