// The optional sections (ids >= 128: corner attributes, OBJ metadata, vertex colours), which
// encode() and decode() walk in the one stream order below. Each kind's encoder reads the
// decoded mesh in one form, DecodedOrder; adding a kind is its id (container.h), its place in
// kOptionalSections, a row in each direction's table (optional_sections.cpp,
// optional_sections_decode.cpp: two tables, so that a decoder links no encoder) and its minor
// version.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "quadzip/quadzip.h"
#include "stream/container.h"

namespace quadzip::stream {

// Stream order, which is also the order decoding applies them in (minor versions 1-2, 3, 4).
inline constexpr SectionId kOptionalSections[] = {SectionId::kAttributes, SectionId::kMetadata, SectionId::kColors};

// True when a direction's table has exactly these kinds in this order.
template <class Row, size_t N>
constexpr bool in_stream_order(const Row (&rows)[N]) {
  if (N != std::size(kOptionalSections)) return false;
  for (size_t i = 0; i < N; ++i)
    if (rows[i].id != kOptionalSections[i]) return false;
  return true;
}

// How the decoder will have the mesh, as every optional section's encoder sees it.
struct DecodedOrder {
  std::span<const uint32_t> vertex_order;                     // decoded vertex i is input vertex [i]
  std::span<const std::pair<uint32_t, uint32_t>> face_order;  // decoded face i: input face .first from corner .second
  std::span<const float> positions;  // decoded positions in decoded order (empty unless needs_decoded_positions)
  std::vector<uint32_t> rank;        // input vertex -> decoded id
  std::vector<uint32_t> corners, offsets;  // the decoded faces over decoded ids (offsets from 0)
};
DecodedOrder decoded_order(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                           std::span<const std::pair<uint32_t, uint32_t>> face_order,
                           std::span<const float> decoded_positions);

// The input checks of every kind the mesh has (sizes, indices, quantizability).
std::optional<Status> check_optional_sections(const Mesh& mesh, const EncodeOptions& options);

// True when some section's encoder reads the decoded positions (the geometric attribute
// predictors do), so that the caller knows whether to provide them.
bool needs_decoded_positions(const Mesh& mesh);

struct EncodedSections {
  std::vector<std::pair<SectionId, std::vector<uint8_t>>> sections;  // in stream order
  uint32_t minor = 0;             // the minor version they need (0: none)
  size_t bytes(SectionId id) const;
  void add_to(std::vector<Section>& out) const;
};
// Every optional section the mesh has, for the mesh as decoded in this order (DecodedOrder is
// built only if it has one); fills the report's attribute fields (orders of the
// texture-coordinate and normal tables, bits, errors) and section sizes.
EncodedSections encode_optional_sections(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                                         std::span<const std::pair<uint32_t, uint32_t>> face_order,
                                         std::span<const float> decoded_positions, const EncodeOptions& options,
                                         EncodeReport* report);

// Applies each optional section the stream has, in stream order, to the decoded mesh.
// Safe on hostile input.
std::optional<Status> decode_optional_sections(const Container& container, Mesh& mesh);

}  // namespace quadzip::stream
