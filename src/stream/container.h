// The .qz container (docs/FORMAT.md, "Container"): magic, major.minor version, payload size,
// CRC-32 of the payload, then sections (id, size, bytes).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "quadzip/types.h"

namespace quadzip {

enum class SectionId : uint8_t { kConnectivity = 1, kGeometry = 2, kDelaunay2D = 3, kRepair = 4, kParts = 5, kFaceList = 6, kSplits = 7, kAttributes = 128, kMetadata = 129, kColors = 130 };

struct Section {
  uint8_t id;
  std::span<const uint8_t> bytes;
};

// What a stream's major version says about its layout: the one place that turns a header
// into what the decoder applies (the optional sections are named by their ids instead).
enum class StreamKind : uint8_t {
  kThesis,      // major 1: the thesis's stream (4-bit opcodes, handle records), raw float32 positions
  kDelaunay2D,  // major 4: one delaunay2d section
  kPolygon,     // major kFormatMajor: forward connectivity, predicted geometry, an optional repair section
};

struct Container {
  uint32_t major = 0, minor = 0;
  StreamKind kind = StreamKind::kPolygon;
  std::vector<Section> sections;  // mandatory ones, in stream order; views into the input
  std::vector<Section> optional;  // optional ones this build knows (kAttributes, kMetadata, kColors), each at most once
  // The bytes of the optional section `id`, or empty if the stream has none.
  std::span<const uint8_t> find(SectionId id) const {
    for (const Section& s : optional)
      if (s.id == uint8_t(id)) return s.bytes;
    return {};
  }
};

inline constexpr size_t kHeaderSize = 20;

// The 20-byte header: magic, version (majors 1, 4 and kFormatMajor), flags, payload size and
// CRC. read_container() starts here; so does a decoder fed the bytes as they arrive.
struct ContainerHeader {
  uint32_t major = 0, minor = 0;
  StreamKind kind = StreamKind::kPolygon;
  uint64_t payload_size = 0;
  uint32_t crc = 0;
};
Result<ContainerHeader> read_header(std::span<const uint8_t> data);

// The known optional sections (id >= 128) that this build reads; others are skipped.
bool is_known_optional(uint8_t id);

// minor: the minor version the sections need (at least 1 with an optional section or parts;
// streams without any such feature are written x.0).
std::vector<uint8_t> write_container(std::span<const Section> sections, uint32_t major, uint32_t minor = 0);

// kSkip only where a later read of the same bytes verifies it (a look at the layout before the
// decode proper): the CRC is a serial pass over the whole stream.
enum class Checksum { kVerify, kSkip };

// Checks magic, version (majors 1, 4 and kFormatMajor), sizes and checksum, and splits the payload into sections. Optional
// sections (id >= 128) this build does not know are skipped; known ones are in `optional`.
Result<Container> read_container(std::span<const uint8_t> data, Checksum checksum = Checksum::kVerify);

}  // namespace quadzip
