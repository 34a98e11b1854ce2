// Split vertices (docs/FORMAT.md 15, section id 7). Exporters often write a vertex per face or per
// seam (flat shading, a per-vertex normal or UV in PLY, STL conversions): the same position many
// times, each copy on its own faces, so the surface falls apart into islands that cost a
// conquest and a position each. Such a mesh is coded welded, one vertex per distinct position,
// and this section says which copy each corner of a welded vertex takes.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "connectivity/thesis_encoder.h"
#include "quadzip/types.h"

namespace quadzip::repair {

struct Welded {
  Mesh mesh;                         // one vertex per distinct referenced position, then the unreferenced ones
  std::vector<uint32_t> welded_of;   // input vertex -> its vertex in `mesh`
};

// The input welded, or nothing when under 1 % of its referenced vertices repeat an earlier
// one's position (bit for bit).
std::optional<Welded> weld(const Mesh& input);

// The section for `input` coded welded (`order`: the welded mesh's decoder order, its faces the
// input's), and final_order: per vertex of the decoded, split mesh, its input vertex.
std::vector<uint8_t> write_splits(const Mesh& input, const Welded& welded, const conn::ConquestOrder& order,
                                  std::vector<uint32_t>& final_order);

// Splits a decoded welded mesh: corners take their copies, the copies (appended after its
// vertices, in the order they first occur) their vertex's position. Hostile input: every count
// and index checked. copies: how many were appended.
std::optional<Status> apply_splits(std::span<const uint8_t> section, Mesh& mesh, uint64_t* copies = nullptr);

}  // namespace quadzip::repair
