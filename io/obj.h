// Wavefront OBJ reading and writing, and file helpers for the CLI. A separate target that
// consumes the public API only.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadzip/quadzip.h"

namespace quadzip::io {

struct ObjFile {
  Mesh mesh;
  std::vector<uint32_t> face_lines;   // 1-based source line of each face
  std::vector<std::string> warnings;  // what was read but not kept, said once per kind
  size_t texcoords = 0, normals = 0;
};

// Parses OBJ text: `v x y z [w]`, `f` with corners a, a/b, a//c, a/b/c (1-based or negative
// relative indices), '\' line continuations. Coordinates are rounded once to the nearest
// float, as strtof does (std::from_chars). Errors name `name:line`.
// `progress` (optional) hears the fraction of the text read, every 4 MB.
Result<ObjFile> parse_obj(std::string_view text, const std::string& name,
                          const std::function<void(double)>& progress = {});
Result<ObjFile> read_obj(const std::string& path);

// Shortest decimal text that reads back to the same float32 bits (std::to_chars).
std::string write_obj(const Mesh& mesh);

// PLY: ascii and binary (little or big endian); vertex x, y, z of any scalar type, faces as
// vertex_indices lists of any degree; vertex u, v (or s, t, texture_u, texture_v) and nx, ny,
// nz, and face texcoord lists, as corner attributes. Other properties are dropped with a warning.
bool looks_like_ply(std::string_view text);
Result<ObjFile> parse_ply(std::string_view text, const std::string& name);
// Binary little-endian PLY, float32 positions (exact), faces up to 255 corners. Attributes
// that are one per vertex become vertex properties (u, v; nx, ny, nz); per-corner texture
// coordinates a face `texcoord` list (MeshLab's). What PLY cannot hold is described in
// *dropped (empty if nothing).
std::string write_ply(const Mesh& mesh, std::string* dropped = nullptr);
// Reads OBJ or PLY, told apart by the file's first line.
Result<ObjFile> read_mesh(const std::string& path, const std::function<void(double)>& progress = {});

Result<std::vector<uint8_t>> read_file(const std::string& path);

// Writes through a temporary file in the same folder and renames it into place, so a
// failure never leaves a partial output. Refuses to replace an existing file unless `force`.
std::optional<Status> write_file_atomic(const std::string& path, std::string_view bytes, bool force);

// Round-trip check: decoded face i must be input face face_order[i] read from its gate corner,
// the face sets must agree as oriented cyclic sequences, and decoded vertex i must be input
// vertex vertex_order[i]: bit for bit when tolerance is 0, else within `tolerance` on every
// coordinate. Returns the first difference, or nullopt; *max_error gets the largest deviation.
std::optional<std::string> compare_roundtrip(const Mesh& original, const Mesh& decoded,
                                             const EncodeReport& report, double tolerance = 0,
                                             double* max_error = nullptr);

}  // namespace quadzip::io
