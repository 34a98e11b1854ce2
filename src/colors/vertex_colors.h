// Vertex colours (docs/FORMAT.md section 11, minor versions 4 and 6): PLY red/green/blue and
// OBJ `v x y z r g b`, per vertex, exactly. Scanners write them as bytes, so a byte mode codes
// 0..255 integers directly; OBJ text holds them as bytes / 255 with a few decimals, or on a
// decimal grid, each coded as its integer; anything else goes through the order-preserving
// float integers. Each vertex is predicted by the mean of its already decoded neighbours.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::color {

// colors: 3 per vertex (or empty). The message names the problem.
std::optional<Status> check_colors(const Mesh& m);

// Section bytes: colours in decoded vertex order (vertex_order[i] = input vertex), decoded
// faces as corners over decoded vertex ids; *minor: the minor version the chosen mode needs.
// to_bytes (EncodeOptions::color_bits = 8): the colours quantized to bytes first (quantized_color),
// *max_error (if given) the largest change.
std::vector<uint8_t> encode_colors(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                                   std::span<const uint32_t> corners, std::span<const uint32_t> offsets,
                                   uint32_t* minor, bool to_bytes = false, double* max_error = nullptr);

// A colour at 8 bits: on the unit scale (every value of the mesh at most 1) the nearest
// k / 255.0f, k = 0..255; on the byte scale the nearest whole number 0..255. Out of range
// (negative, above 255, NaN) is clamped (NaN to 0).
float quantized_color(float x, bool unit_scale);

// How a colour section codes its values, for `quadzip info`: "bytes", "floats",
// "bytes / 255, 6 decimals", "bytes / 255.0f", "decimal grid, 4 decimals" ("" if unreadable).
std::string describe_colors(std::span<const uint8_t> section);

// Adds the colours to a decoded mesh. Safe on hostile input.
std::optional<Status> decode_colors(std::span<const uint8_t> section, Mesh& mesh);

}  // namespace quadzip::color
