// The corners of a face list (vertex per corner, face offsets) as a small corner table: each
// corner's face, its next and previous corner in the face, and its twin (the corner of the
// neighbouring face whose edge runs back along this corner's outgoing edge; kNoTwin on a
// border). Shared by the coders of the optional sections, which all run on the decoded faces.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/twins.h"

namespace quadzip::core {

struct Corners {
  std::span<const uint32_t> vertex, offsets;
  std::vector<uint32_t> face_of, twin;
  Corners(std::span<const uint32_t> corner_vertex, std::span<const uint32_t> face_offsets)
      : vertex(corner_vertex), offsets(face_offsets) {
    face_of.reserve(vertex.size());
    for (size_t f = 0; f + 1 < offsets.size(); ++f)
      for (uint32_t k = offsets[f]; k < offsets[f + 1]; ++k) face_of.push_back(uint32_t(f));
    twin = match_twins(
               uint32_t(vertex.size()), [&](uint32_t c) { return vertex[c]; },
               [&](uint32_t c) { return vertex[next(c)]; })
               .twin;
  }
  size_t face_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  uint32_t next(uint32_t c) const { return c + 1 == offsets[face_of[c] + 1] ? offsets[face_of[c]] : c + 1; }
  uint32_t prev(uint32_t c) const { return c == offsets[face_of[c]] ? offsets[face_of[c] + 1] - 1 : c - 1; }
};

}  // namespace quadzip::core
