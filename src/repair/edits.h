// The repair section (docs/FORMAT.md section 10): the edits that turn the decoded manifold
// pieces back into the input (faces turned back, vertex copies merged, faces stored as they
// are), written by the encoder and applied, as hostile input, by the decoder.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "quadzip/types.h"

namespace quadzip::repair {

// A face appended as a repeat of a decoded face (after the turns and merges): its corner j is
// that face's corner (rotation + j) mod d, or (rotation - j) mod d turned.
struct RepeatedFace {
  uint32_t face = 0, rotation = 0;
  bool turned = false;
  bool operator==(const RepeatedFace&) const = default;
};

// The edits in decoder terms.
struct Edits {
  std::vector<uint32_t> flips;                          // decoded faces to turn back, ascending
  std::vector<std::pair<uint32_t, uint32_t>> merges;    // (copy, target) decoded vertices, copies ascending
  std::vector<uint32_t> extra_offsets{0}, extra_corners;  // faces appended, over final vertex ids
  std::vector<RepeatedFace> repeats;                    // appended after those, faces ascending
};

// faces, vertices: the decoded pieces' counts (a bit per face codes the turns, one per vertex
// the copies).
std::vector<uint8_t> write_edits(const Edits& e, uint32_t faces, uint32_t vertices);

// Applies the section to a decoded mesh (every count, id and bit checked).
std::optional<Status> apply_edits(std::span<const uint8_t> section, Mesh& mesh, Edits* out = nullptr);

}  // namespace quadzip::repair
