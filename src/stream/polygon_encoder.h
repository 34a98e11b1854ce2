// The polygon codec's mandatory sections for one mesh (format 13, or the thesis's format 1):
// what encode() writes for a whole mesh, and the chunked coder (chunks/chunked_encoder.h) for
// each of its parts. code_mesh() picks between the two by size.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "connectivity/forward_codec.h"
#include "connectivity/thesis_encoder.h"
#include "geometry/geometry_codec.h"
#include "quadzip/quadzip.h"
#include "stream/container.h"

namespace quadzip::stream {

struct OwnedSection {
  SectionId id;
  std::vector<uint8_t> bytes;
};

// The mandatory sections of a polygon stream and how the decoder orders the mesh.
struct PolygonCode {
  uint32_t format = kFormatMajor;     // what was written (kThesisFormat if the forward coder could not)
  std::vector<OwnedSection> sections;  // in stream order: connectivity and geometry, or a chunked stream's
  size_t bytes_connectivity = 0, bytes_geometry = 0;
  uint32_t minor = 0;                 // the minor version the sections need (5 for parts)
  uint32_t parts = 0;                 // chunked: the part count (0: not chunked)
  conn::ConquestOrder order;
  std::vector<float> decoded_positions;  // decoder order, when asked for
  geom::GeometryChoice choice;
  conn::ForwardCost cost;
  std::string fallback;  // why format 13 was not written
  std::vector<Section> views() const;
};

struct PolygonParams {
  bool want_cost = false;       // the connectivity's cost split (for reports)
  bool want_positions = false;  // decoded_positions
  // Per input vertex (or empty): 1 if the decoder drops the vertex's position (vertex copies
  // of a repaired mesh, a chunked stream's border copies). The geometry is coded twice, with
  // them at their predictions (costing almost nothing, but maybe predicting their neighbours
  // worse) and at their true positions, and the smaller kept.
  std::span<const uint8_t> droppable;
  const geom::GridBox* box = nullptr;     // quantized: the grid (default: the mesh's own box)
  std::optional<geom::TableUse> tables;   // the residual coding (default: by options and size)
};

// The residual coding for a mesh of this many vertices (a chunked stream's parts all take
// the whole mesh's): static tables where their bytes are negligible and their fixed
// frequencies fit (docs/ALGORITHM.md 14), as options.residual_coding asks.
geom::TableUse residual_tables_for(const EncodeOptions& options, uint64_t vertex_count);

// Quantized positions need finite ones: an infinite coordinate made the grid's box infinite and
// every other vertex decode at its corner, and a NaN came back as 0. The first one is named.
std::optional<Status> check_quantizable_positions(std::span<const float> positions, const EncodeOptions& options);

// One mesh, unchunked.
Result<PolygonCode> code_polygon(const Mesh& mesh, const EncodeOptions& options, const PolygonParams& params);

// code_polygon(), or the chunked coder where options.part_faces asks for parts.
Result<PolygonCode> code_mesh(const Mesh& mesh, const EncodeOptions& options, const PolygonParams& params);

}  // namespace quadzip::stream
