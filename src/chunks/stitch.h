// The parts section of a chunked stream (docs/FORMAT.md, "Parts"): which of each part's
// vertices are copies of a vertex that another part (or another fan of the same part) owns,
// and which. A part's vertices other than its copies get the next global ids, part by part in
// local order, so the copies' targets are global ids; the decoder turns every part's local
// ids into global ones from this section alone, before or while the parts decode.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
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

// The same, one part at a time as each part's vertex count becomes known (a stream whose bytes
// are still arriving): the copies are coded in part order and name only earlier ids.
class StitchReader {
 public:
  // Reads the part count; `section` must outlive the reader.
  static Result<StitchReader> open(std::span<const uint8_t> section, uint64_t max_copies);
  StitchReader(StitchReader&&) noexcept;
  StitchReader& operator=(StitchReader&&) noexcept;
  ~StitchReader();
  uint32_t part_count() const;
  uint32_t parts_read() const;
  // Part parts_read()'s copies, given its local vertex count, with the same checks as
  // read_stitch; its owned vertices start at global id given() before the call.
  Result<std::vector<Copy>> next(uint32_t vertex_count);
  uint64_t given() const;  // global ids given so far (the owned vertices of the parts read)
  uint64_t copies() const;  // copies read so far
  // After the last part: the section did not run short.
  std::optional<Status> finish() const;

 private:
  struct State;
  explicit StitchReader(std::unique_ptr<State> s);
  std::unique_ptr<State> state_;
};

// The part count the section declares (kCorrupt/kTruncated if none).
Result<uint32_t> stitch_part_count(std::span<const uint8_t> section);

}  // namespace quadzip::chunks
