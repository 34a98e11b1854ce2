// Stanford PLY: reading (ASCII and binary) and writing (binary little-endian).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "quadzip/io/mesh_file.h"

namespace quadzip::io {

// PLY: ascii and binary (little or big endian); vertex x, y, z of any scalar type, faces as
// vertex_indices lists of any degree; vertex u, v (or s, t, texture_u, texture_v) and nx, ny,
// nz, and face texcoord lists, as corner attributes. Other properties are dropped with a warning.
bool looks_like_ply(std::string_view text);
Result<MeshFile> parse_ply(std::string_view text, const std::string& name);

// A binary little-endian PLY holding only what a part-by-part encode reads in place (as
// quadzip writes it): element vertex of float x, y, z, then element face of one list of uchar
// counts and int or uint vertex_indices; else nullopt. The vertex body starts at vertex_at
// (12 bytes a vertex, within the text), the face body at face_at (unchecked: read with care).
struct PlainPly {
  uint64_t vertices = 0, faces = 0;
  size_t vertex_at = 0, face_at = 0;
};
std::optional<PlainPly> plain_binary_ply(std::string_view text);

// Binary little-endian PLY, float32 positions (exact), faces up to 255 corners. Attributes
// that are one per vertex become vertex properties (u, v; nx, ny, nz); per-corner texture
// coordinates a face `texcoord` list (MeshLab's). What PLY cannot hold is described in
// *dropped (empty if nothing).
// Binary PLY of positions and faces written part by part (quadzip::decode_parts): the header
// for the totals, then each part's vertex bytes at ply_vertex_offset() and face bytes at
// ply_face_offset(); exactly write_ply()'s bytes for a mesh without attributes.
std::string ply_header(uint64_t vertices, uint64_t faces);
uint64_t ply_vertex_offset(size_t header_bytes, uint64_t first_vertex);
uint64_t ply_face_offset(size_t header_bytes, uint64_t vertices, uint64_t first_face, uint64_t first_corner);
void append_ply_vertices(std::span<const float> positions, std::string& out);
// False if a face has more than 255 corners (PLY's uchar count), with nothing appended.
bool append_ply_faces(std::span<const uint32_t> face_offsets, std::span<const uint32_t> corners, std::string& out);

// threads: write a large mesh's body on this many threads (0: one per core); the same bytes.
std::string write_ply(const Mesh& mesh, std::string* dropped = nullptr, unsigned threads = 1);

}  // namespace quadzip::io
