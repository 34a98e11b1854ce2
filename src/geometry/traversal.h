// The order in which a triangle mesh's positions are coded (docs/FORMAT.md 6.1): not the
// connectivity's own vertex order but a traversal of the faces that visits a vertex, where it
// can, once two or more of its triangles are decoded, so that more vertices have several
// parallelograms to average (Draco's "max prediction degree" traversal, as in its -cl 10).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace quadzip::geom {

// corners: 3 vertex ids per triangle (ids < vertex_count, a manifold, consistently oriented
// mesh). twins (may be empty): per corner, where the twin of its half-edge starts (kNone on a
// border), as the forward decoder gives them; else they are found here. Returns every vertex
// once: the faces' vertices in traversal order, then the vertices no face references, ascending.
std::vector<uint32_t> prediction_degree_order(uint32_t vertex_count, std::span<const uint32_t> corners,
                                              std::span<const uint32_t> twins = {});

// Per corner c of a manifold triangle mesh (corners as above): the corner where the twin of
// the half-edge c -> next(c) starts, kNone on a border (the first pairing found stands).
std::vector<uint32_t> find_twins(uint32_t vertex_count, std::span<const uint32_t> corners);

// Whether the geometry of a mesh coded by its connectivity section (not the thesis's stream,
// not a face list) takes that order: when every face is a triangle (offsets: face starts and
// the end, empty when every face is a quad). Elsewhere the conquest's own order serves: a
// quad's parallelogram needs its three other corners, which the conquest introduces first.
bool uses_traversal_order(std::span<const uint32_t> offsets);

// out[i] = in[order[i]] for 3 floats per vertex (into coding order), or back (from it).
void positions_to_order(std::span<const float> in, std::span<const uint32_t> order, std::vector<float>& out);
void positions_from_order(std::span<const float> in, std::span<const uint32_t> order, std::vector<float>& out);

}  // namespace quadzip::geom
