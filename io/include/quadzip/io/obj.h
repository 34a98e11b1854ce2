// Wavefront OBJ text: reading and writing.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "quadzip/io/mesh_file.h"

namespace quadzip::io {

// Parses OBJ text: `v x y z [w]`, `f` with corners a, a/b, a//c, a/b/c (1-based or negative
// relative indices), '\' line continuations. Coordinates are rounded once to the nearest
// float, as strtof does (std::from_chars). Errors name `name:line`.
// `progress` (optional) hears the fraction of the text read, every 4 MB.
Result<MeshFile> parse_obj(std::string_view text, const std::string& name,
                           const std::function<void(double)>& progress = {});
Result<MeshFile> read_obj(const std::string& path);

// Shortest decimal text that reads back to the same float32 bits (std::to_chars).
std::string write_obj(const Mesh& mesh);

// The `v` lines of positions (3 per vertex) and the `f` lines of faces (offsets from 0 into
// corners, which hold 0-based vertex ids), appended to out as write_obj() writes them: for
// writing a mesh part by part (decode_parts()), each part's vertices, then its faces.
void append_obj_vertices(std::span<const float> positions, std::string& out);
void append_obj_faces(std::span<const uint32_t> face_offsets, std::span<const uint32_t> corners, std::string& out);

}  // namespace quadzip::io
