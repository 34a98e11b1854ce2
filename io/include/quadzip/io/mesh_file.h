// A mesh as read from a file, with what the codec's Mesh does not hold: each face's source
// line (so errors can name it) and the warnings about what was read but not kept.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::io {

struct MeshFile {
  Mesh mesh;
  std::vector<uint32_t> face_lines;   // 1-based source line of each face (OBJ; empty for PLY)
  std::vector<std::string> warnings;  // what was read but not kept, said once per kind
  size_t texcoords = 0, normals = 0;
};

}  // namespace quadzip::io
