// For tests only: encode_geometry() choosing mirror copies by coding both ways, always (the
// encoder skips the pass without copies where its estimate says they win clearly;
// Geometry.MirrorEstimateChoosesAsCodingBothWays checks that estimate against this).
#pragma once

#include "geometry/geometry_codec.h"

namespace quadzip::geom {

std::vector<uint8_t> encode_geometry_choosing_mirror_exactly(std::span<const float> positions, Topology& topo,
                                                             uint32_t quantization_bits, GeometryChoice* choice,
                                                             TableUse tables);

}  // namespace quadzip::geom
