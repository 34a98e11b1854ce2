// Method DELAUNAY2D (container major 4, docs/FORMAT.md section 7): a planar or 2.5D triangle
// mesh as its vertices (border loops first) plus the Lawson flips that turn it into the
// constrained Delaunay triangulation of those vertices; the decoder rebuilds that CDT and
// replays the flips backwards.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::planar {

enum class Grid : uint8_t { kQuantized = 0, kDecimal = 1, kBinary = 2 };

struct PlanarReport {
  std::vector<uint32_t> vertex_order;                  // decoded vertex i is input vertex [i]
  std::vector<std::pair<uint32_t, uint32_t>> face_order;  // decoded face i = input face .first from corner .second
  uint64_t flips = 0;
  uint32_t rounds = 0, loops = 0;
  bool clockwise = false, has_z = false;
  Grid grid = Grid::kQuantized;
  uint32_t bits = 0, decimals = 0;
  double max_error = 0;
  size_t bytes_connectivity = 0, bytes_geometry = 0;
};

// The section's bytes. Error::kNotPlanar (and kNotQuad, kBadIndex, kDegenerateFace,
// kNonManifold*) refuse the mesh naming the first offending element; Error::kTooLarge means
// the method's limits are exceeded (positions off a 28-bit grid, too many flips or too much
// triangulation work): the caller may fall back to the polygon coder.
// decoded_positions (optional): the positions the decoder will produce, in its vertex order.
Result<std::vector<uint8_t>> encode_planar(const Mesh& mesh, uint32_t quantization_bits, PlanarReport* report,
                                           std::vector<float>* decoded_positions = nullptr);

// Safe on untrusted input.
Result<Mesh> decode_planar(std::span<const uint8_t> section, PlanarReport* info);

}  // namespace quadzip::planar
