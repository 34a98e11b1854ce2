// For tests only: encode_geometry() choosing mirror copies by coding both ways, always (the
// encoder skips the pass without copies where its estimate says they win clearly;
// Geometry.MirrorEstimateChoosesAsCodingBothWays checks that estimate against this).
#pragma once

#include "geometry/geometry_codec.h"

namespace quadzip::geom {

std::vector<uint8_t> encode_geometry_choosing_mirror_exactly(std::span<const float> positions, Topology& topo,
                                                             uint32_t quantization_bits, GeometryChoice* choice,
                                                             TableUse tables);

// For tests only: the encoder's choice of triangle terms (predict.h) always takes the first
// alone, as a baseline for what choosing gains (the stream still codes the choice).
void choose_first_triangle_for_testing(bool first);

// For tests only: whether the encoder codes the pivot residuals with shared models (coding bit
// 3): kSmaller (the default) tries both where smaller_of_model_sets() does and keeps the smaller;
// kNever and kAlways code one way only (kAlways wherever the models are adaptive).
enum class SharedModels : uint8_t { kSmaller, kNever, kAlways };
void choose_shared_models_for_testing(SharedModels choice);

// For tests only: the same for plane residuals (coding bit 4, integer modes): kSmaller tries
// both, kNever and kAlways code one way.
void choose_plane_residuals_for_testing(SharedModels choice);

}  // namespace quadzip::geom
