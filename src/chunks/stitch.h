// The parts section of a chunked stream (docs/FORMAT.md, "Parts"): which of each part's
// vertices are copies of a vertex that another part (or another fan of the same part) owns,
// and which. A part's vertices other than its copies get the next global ids, part by part in
// local order, so the copies' targets are global ids; the decoder turns every part's local
// ids into global ones from this section alone, before or while the parts decode.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::chunks {

struct Copy {
  uint32_t local;   // the copy's id in its part's decoded order
  uint32_t target;  // the global id of the vertex it is
};

struct Stitch {
  std::vector<std::vector<Copy>> copies;  // per part, ascending local ids
};

// The section: varint part count, then the copies range-coded (local gaps and targets, each
// target predicted one step along from the last, as borders run).
std::vector<uint8_t> write_stitch(const Stitch& s);

// vertex_counts: each part's local vertex count (from its connectivity header). Hostile input:
// a copy's local id must be below its part's count and ascending, its target below the ids
// given so far (the earlier parts' and this part's owned vertices); copies in all at most
// max_copies. first_global[p] (P + 1 entries) receives where part p's owned vertices start.
Result<Stitch> read_stitch(std::span<const uint8_t> section, std::span<const uint32_t> vertex_counts,
                           uint64_t max_copies, std::vector<uint64_t>* first_global);

// The part count the section declares (kCorrupt/kTruncated if none).
Result<uint32_t> stitch_part_count(std::span<const uint8_t> section);

}  // namespace quadzip::chunks
