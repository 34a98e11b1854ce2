// The decoder's constrained Delaunay triangulation (design/delaunay2d.md sections 3 and 6):
// points 0..m-1, boundary loops as consecutive index runs (loop i has edges (s+j, s+(j+1) mod
// k_i), the domain on its left). Exact and deterministic: the result depends only on the
// points and loops, never on insertion order, because it ends with the canonical Lawson pass.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "planar/tri_table.h"
#include "quadzip/types.h"

namespace quadzip::planar {

// Triangles of the domain only, loop edges with o == kNoCorner, every other edge locally
// Delaunay under illegal(). Errors (Error::kCorrupt) name the reason: duplicate points, a
// vertex on a loop edge, crossing loop edges, a domain on both sides of a loop edge or leaking
// past the outer loops, a vertex outside the domain, or more work than the format allows
// (work_limit elementary steps; the encoder uses the same limit and falls back).
Result<TriTable> build_cdt(std::span<const Point> points, std::span<const uint32_t> loop_sizes,
                           uint64_t work_limit);

// The work limit of the format for m triangulated vertices.
inline uint64_t cdt_work_limit(uint64_t m) { return 512 * m + (uint64_t{1} << 22); }

// Hilbert-curve order of the points (ties by x, then y): the insertion order of the
// construction, and the encoder's order of interior vertices.
std::vector<uint32_t> hilbert_order(std::span<const Point> points, std::span<const uint32_t> subset);

}  // namespace quadzip::planar
