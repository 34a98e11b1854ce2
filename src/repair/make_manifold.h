// Lossless coding of messy meshes (docs/ALGORITHM.md section 11, docs/FORMAT.md section 10):
// cut the input into manifold, consistently oriented pieces that the codec takes, and keep the
// short list of edits that restores the input exactly: vertex copies to merge back, faces to
// turn back, and faces the codec cannot hold (a vertex twice, fewer than three corners) stored
// as they are.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "quadzip/types.h"
#include "repair/edits.h"

namespace quadzip::repair {

struct Pieces {
  Mesh mesh;                          // manifold and consistently oriented; no attributes
  std::vector<uint32_t> original;     // per vertex of `mesh`: the input vertex (copies point back)
  std::vector<uint32_t> input_face;   // per face of `mesh`: the input face
  std::vector<uint8_t> flipped;       // per face of `mesh`: its corners run backwards
  std::vector<uint32_t> kept_out;     // input faces left out of `mesh` (stored as they are)
  // Input faces left out because they repeat an earlier face of `mesh` (the same corners in the
  // same cyclic order or turned: double-sided models, tetrahedra sharing a face): (face, the
  // face it repeats).
  std::vector<std::pair<uint32_t, uint32_t>> repeats;
  size_t detached_faces = 0;          // faces cut loose entirely to make the rest manifold
};

// Fails only where no cut helps (a bad vertex index, or more cutting than the bound allows),
// with the codec's own message.
Result<Pieces> make_manifold(const Mesh& input);

}  // namespace quadzip::repair
