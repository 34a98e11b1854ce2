// A parsed stream: the container checked and its mandatory sections found by the stream's
// kind (container.h's StreamKind), nothing decoded yet. decode() and inspect() start here.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "quadzip/types.h"
#include "stream/container.h"

namespace quadzip::stream {

struct StreamLayout {
  Container container;                    // the optional sections are read from here
  StreamKind kind = StreamKind::kPolygon;
  uint32_t major = 0, minor = 0;
  // kPolygon and kThesis: connectivity and geometry; kDelaunay2D: `connectivity` is its one
  // section (connectivity and positions together).
  std::span<const uint8_t> connectivity, geometry;
  std::span<const uint8_t> repair;        // empty unless the input was messy
  bool repaired = false;                  // the repair section applies
  bool face_list = false;                 // kPolygon: `connectivity` is a face list (id 6)
  std::span<const uint8_t> splits;        // kPolygon: the split vertices (id 7), empty if none
  uint32_t vertex_count = 0;              // kPolygon and kThesis: the count leading the connectivity
  // kPolygon in parts (minor 5): the parts section, and each part's connectivity and geometry
  // (then `connectivity` and `geometry` are empty, and vertex_count 0).
  std::span<const uint8_t> parts_section;
  struct Part {
    std::span<const uint8_t> connectivity, geometry;
    uint32_t vertex_count = 0;
  };
  std::vector<Part> parts;
};

Result<StreamLayout> parse_layout(std::span<const uint8_t> data, Checksum checksum = Checksum::kVerify);

// The vertex count that leads every connectivity layout (kTruncated if none).
Result<uint32_t> leading_vertex_count(std::span<const uint8_t> connectivity);

}  // namespace quadzip::stream
