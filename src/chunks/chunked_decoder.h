// The chunked stream's decoder: the parts section read first (every part's local ids become
// global ones from it alone), then the parts decoded at once on up to `threads` threads and
// put in place in part order. Safe on hostile input.
#pragma once

#include <optional>

#include "quadzip/quadzip.h"
#include "quadzip/types.h"
#include "stream/layout.h"
#include "stream/mesh_decoder.h"

namespace quadzip::chunks {

// The stitched mesh, before the repair edits and the optional sections.
Result<Mesh> decode_parts(const stream::StreamLayout& layout, stream::DecodeFacts* facts, unsigned threads);

// The parts handed to `sink` in order, each in global terms, without one mesh of them all
// (quadzip::decode_parts() over a stream in parts).
std::optional<Status> decode_parts(const stream::StreamLayout& layout, PartSink& sink, unsigned threads);

}  // namespace quadzip::chunks
