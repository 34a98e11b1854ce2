// The chunked stream's decoder: the parts section read first (every part's local ids become
// global ones from it alone), then the parts decoded at once on up to `threads` threads and
// put in place in part order. Safe on hostile input.
#pragma once

#include <memory>
#include <optional>
#include <span>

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

// The parts of a stream whose bytes are still arriving (quadzip::StreamDecoder): opened on the
// parts section, which calls sink.begin() with the part count alone (StreamTotals::complete
// false); then add() each part's two sections, complete, as they arrive, and decode_pending()
// to decode those added since its last call and hand them to the sink in order; finish() after
// the last. The same checks as decode_parts(layout, sink) part by part; the bound on all
// copies (FORMAT.md 13) is kept against stream_bytes as they come and checked exactly at
// finish().
class PartStream {
 public:
  // stream_bytes: the payload's size, which bounds the copies until the parts' own sizes do.
  static Result<PartStream> open(std::span<const uint8_t> parts_section, PartSink& sink, uint64_t stream_bytes);
  PartStream(PartStream&&) noexcept;
  PartStream& operator=(PartStream&&) noexcept;
  ~PartStream();
  uint32_t part_count() const;
  uint32_t parts_added() const;
  // The bytes (and the parts section's) must stay valid until decode_pending() returns (its
  // spans are kept: a std::vector moved keeps them).
  std::optional<Status> add(std::span<const uint8_t> connectivity, std::span<const uint8_t> geometry);
  std::optional<Status> decode_pending(unsigned threads);
  std::optional<Status> finish();

 private:
  struct State;
  explicit PartStream(std::unique_ptr<State> s);
  std::unique_ptr<State> state_;
};

}  // namespace quadzip::chunks
