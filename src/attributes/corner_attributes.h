// The corner-attribute section (docs/FORMAT.md section 8): texture coordinates and normals
// per corner, with their seams, after any connectivity. Corners are visited in decoded face
// order; each corner's entry is coded relative to the entries already used at its vertex
// (usually "the same as before" or "a new entry"), and the table values in order of first use.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::attr {

// What the encoder needs to know about the decoded mesh: decoded face i is input face
// face_order[i].first read from corner .second; input vertex v is decoded vertex rank[v].
struct DecodedOrder {
  std::span<const std::pair<uint32_t, uint32_t>> face_order;
  std::span<const uint32_t> rank;
};

bool has_attributes(const Mesh& m);
// Checks sizes and indices; the message names the first bad corner.
std::optional<Status> check_attributes(const Mesh& m);

// 0: lossless. Texture coordinates: a grid of 2^bits - 1 steps on their bounding box's
// largest side; normals: the octahedral square with 2^bits - 1 steps per side.
struct Quantization {
  uint32_t texcoord_bits = 0, normal_bits = 0;
};

// Quantized attributes must be finite (the message names the first that is not).
std::optional<Status> check_quantizable(const Mesh& m, const Quantization& q);

// Section bytes; `positions` are the decoded positions in decoded vertex order (empty: only
// the minor-1 predictors); *minor gets the minor version the section needs (1, or 2 when a
// geometric predictor paid). texcoord_order / normal_order get the decoded table order,
// *_error the largest deviation of a quantized component (normals: of the unit normal).
std::vector<uint8_t> encode_attributes(const Mesh& mesh, const DecodedOrder& order, const Quantization& q,
                                       std::span<const float> positions, uint32_t* minor,
                                       std::vector<uint32_t>* texcoord_order, std::vector<uint32_t>* normal_order,
                                       double* texcoord_error, double* normal_error);

// What the section's headers say of each table: its coded bytes and its coding in words
// (empty when absent). Reads the headers only.
struct TableCoding {
  size_t bytes = 0;
  std::string words;
};
std::pair<TableCoding, TableCoding> describe_attributes(std::span<const uint8_t> section);

// Adds the attributes to a decoded mesh (faces and vertices already there). Safe on hostile input.
std::optional<Status> decode_attributes(std::span<const uint8_t> section, Mesh& mesh);

}  // namespace quadzip::attr
