// The forward connectivity section: the thesis's opcodes conquered in the same order, decoded
// forward with an exact boundary and entropy coded with degree contexts (design/entropy.md).
// Handle records are replaced by pin and target tokens.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "connectivity/edge_table.h"
#include "connectivity/thesis_encoder.h"
#include "quadzip/types.h"

namespace quadzip::conn {

// Estimated bytes per category (sum of -log2 p over the coded decisions), for reports.
struct ForwardCost {
  double opcodes = 0, holes = 0, aux = 0;
  size_t header_bytes = 0;  // counts and component roots, exactly
};

// The whole section. Fails (with a message) only if the forward hypothesis does not hold for
// this mesh; the caller then falls back to the thesis's stream. A header flag may switch on
// two-way target tokens (a direction bit), where they pay.
Result<std::vector<uint8_t>> encode_forward_connectivity(const EdgeTable& table, ConquestOrder* order,
                                                         ForwardCost* cost);

struct ForwardDecoded {
  uint32_t vertex_count = 0;
  uint32_t quad_count = 0, polygon_count = 0, hole_count = 0, component_count = 0;
  uint64_t polygon_corners = 0;  // corners of the faces other than quads
  // Real faces in conquest order, each from its gate corner; offsets (face starts plus the end)
  // only when some face is not a quad.
  std::vector<uint32_t> corners, offsets;
  // The decoder's checks make every vertex one fan and every face's vertices distinct; what it
  // cannot see is a repeated edge. A repeat needs a new edge between two vertices that already
  // existed, and these are listed here (both directions are to be checked on the final faces).
  std::vector<std::pair<uint32_t, uint32_t>> unverified_edges;
  // If asked for: per corner, the corner where the twin of its half-edge (corner -> next
  // corner) starts, kNone on a border.
  std::vector<uint32_t> twins;
};

// Safe on untrusted input: memory grows with the faces actually decoded (a first reservation
// from the counts is capped).
Result<ForwardDecoded> decode_forward_connectivity(std::span<const uint8_t> section, ForwardCost* cost,
                                                   bool want_twins = false);

// Only the header (counts), for inspect().
Result<ForwardDecoded> read_forward_header(std::span<const uint8_t> section);

}  // namespace quadzip::conn
