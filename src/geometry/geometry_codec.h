// The geometry section (docs/FORMAT.md, "Geometry"): positions in decoder order, predicted
// from the decoded connectivity, in one of four modes.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "geometry/topology.h"
#include "quadzip/types.h"

namespace quadzip::geom {

enum class Mode : uint8_t { kRaw = 0, kQuantized = 1, kFloat = 2, kDecimal = 3 };

// The residual coding: adaptive models, static tables, or tables unless
// they come out more than 1 % larger than the adaptive models (both are coded in one pass;
// regular meshes with long runs of exact predictions favour the adaptive models).
enum class TableUse : uint8_t { kNo, kYes, kUnlessLarger };

struct GeometryChoice {
  Mode mode = Mode::kRaw;
  uint32_t bits = 0;      // quantized
  uint32_t decimals = 0;  // decimal grid
  double max_error = 0;   // quantized: the guaranteed bound, step / 2
  int mirror_axis = -1;   // the mirror copies' axis, -1 none
  bool tables = false;    // residual classes from static tables
  bool shared_models = false;  // adaptive residual models shared by coordinates and groups (kSharedModelsBit)
  bool traversal_order = false;  // positions in the traversal's order (kTraversalOrderBit)
  bool plane_residuals = false;  // residuals across the local surface plane (kPlaneResidualsBit)
};

// The quantization grid's box: the smallest corner of the finite coordinates and the largest
// side (Draco's grid: step = extent / (2^bits - 1)). threads: 0 for all cores.
struct GridBox {
  float min[3] = {0, 0, 0};
  float extent = 0;
};
GridBox grid_box(std::span<const float> positions, unsigned threads = 1);

// True if the positions, on a 16-bit grid of their box (grid_box's), look mirror-symmetric about an
// axis-aligned plane (the test the integer modes run before trying mirror copies): mirror
// partners may lie in different parts, so such meshes are not cut. threads: 0 for all cores.
bool looks_mirror_symmetric(std::span<const float> positions, const GridBox& box, unsigned threads = 1);

// positions: 3 floats per vertex in decoder order. quantization_bits = 0: lossless (the
// smallest of raw, float and decimal-grid coding); else 1..30 bits on the bounding box.
// free (may be empty): per vertex, 1 if the decoder will drop its position (a repaired mesh's
// vertex copies); such a vertex takes its prediction, costing almost nothing.
// The integer modes may code mirror copies; residuals are pivot-binarised with a bypass bit
// stream, their classes from adaptive models or (tables) from static tables, for speed.
std::vector<uint8_t> encode_geometry(std::span<const float> positions, Topology& topo,
                                     uint32_t quantization_bits, GeometryChoice* choice,
                                     std::span<const uint8_t> free, TableUse tables = TableUse::kNo,
                                     const GridBox* box = nullptr);
// The same, except that quantized coding (bits > 0) turns `positions` into their grid values in
// place (the caller is done with them) instead of allocating a second array; lossless coding
// leaves them as they are. box (quantized): this grid instead of the positions' own, which it
// must contain (the parts of a chunked stream share the whole mesh's).
std::vector<uint8_t> encode_geometry_in_place(std::vector<float>& positions, Topology& topo,
                                              uint32_t quantization_bits, GeometryChoice* choice,
                                              std::span<const uint8_t> free, TableUse tables = TableUse::kNo,
                                              const GridBox* box = nullptr);

// After encode_geometry_in_place() with quantization_bits > 0: turns `grid` (the positions
// turned into their grid values) into the positions the decoder will produce from `section`,
// read from its header only. Vertices the decoder drops (`free`) keep their input's grid value.
void grid_to_decoded_positions(std::vector<float>& grid, std::span<const uint8_t> section);

// The corner lists a decoder should build for this section (topology.h): all of them for
// mirror copies, whose candidates are neighbours of any vertex; else only the predictor's,
// well under half the memory. Reads the header only; a bad one gives kPredictor
// (decode_geometry reports it).
CornerLists corner_lists_for(std::span<const uint8_t> section);

// Bit 1 of the residual-coding byte: the positions come in the order of
// prediction_degree_order() (traversal.h) over the topology relabelled by it, which the caller
// builds; decode_geometry() neither knows nor checks which order its topology is in.
inline constexpr uint8_t kTraversalOrderBit = 2;
// Bit 2: isolated vertices are predicted by anchors (6.1 step 0); the encoder sets it when the
// topology carries anchors (Topology::set_anchors).
inline constexpr uint8_t kAnchoredBit = 4;
// Bit 3: the pivot residuals share one set of models (pivot_residuals.h; never with tables).
// The encoder tries it on meshes of at most kSharedModelsUpTo vertices and keeps the smaller.
inline constexpr uint8_t kSharedModelsBit = 8;
inline constexpr uint32_t kSharedModelsUpTo = 8192;
// Bit 4 (integer modes): each residual's coordinate nearest the local normal is predicted from
// the other two (plane_residuals.h). The encoder keeps it where it pays for its decode time
// (1 % smaller; 0.5 % below kSharedModelsUpTo vertices): scans gain (nefertiti 6 %), regular
// quad meshes do not.
inline constexpr uint8_t kPlaneResidualsBit = 16;
// The minor version a geometry section needs (FORMAT.md 6.8): 7 with plane residuals, else 0.
inline uint32_t minor_needed(const GeometryChoice& c) { return c.plane_residuals ? 7 : 0; }
bool in_traversal_order(std::span<const uint8_t> section);
void mark_traversal_order(std::vector<uint8_t>& section);  // sets the bit (modes 1-3)

// Decodes into `positions` (resized to 3 * vertex_count). Safe on untrusted input.
// The coders take a topology with either kind of corner lists (topology.h). Encoding may find
// that mirror copies pay, whose candidates read any vertex's neighbours: it then rebuilds
// `topo` with all lists (complete_all_lists(), the old ones freed first). Decoding a mirror
// section from only the predictor's lists builds all of them beside (corner_lists_for() lets a
// decoder build the right ones at once).
Result<std::vector<float>> decode_geometry(std::span<const uint8_t> section, const Topology& topo,
                                           GeometryChoice* choice);

}  // namespace quadzip::geom
