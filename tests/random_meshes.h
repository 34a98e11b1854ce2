// Random manifold quad meshes for the round-trip campaign: voxel surfaces of any genus and
// with several components, face deletions with pinched vertices split into fans (many holes,
// isolated vertices), odd tubes and tori, and random relabelling of vertices, faces and
// corner rotations. Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "quadzip/quadzip.h"

namespace quadzip::gen {

using Faces = std::vector<std::vector<uint32_t>>;

Mesh make_mesh(uint32_t nv, const Faces& faces);  // positions: a deterministic function of id

Mesh torus_grid(uint32_t m, uint32_t n);            // m x n quads, closed, genus 1
// torus_grid(n, n) placed on a real torus (radii 3 and 1), each vertex moved by up to
// `jitter` edges per axis: a scan-like surface.
Mesh jittered_torus(std::mt19937& rng, uint32_t n, double jitter);
// The same torus sampled irregularly along itself: each vertex's angles moved by up to `jitter`
// steps, so it stays on the surface (a scan's irregular sampling of a smooth surface).
Mesh surface_jittered_torus(std::mt19937& rng, uint32_t n, double jitter);
Mesh tube(uint32_t around, uint32_t along);         // open cylinder: two loops of `around`
Mesh plane_grid(uint32_t m, uint32_t n);
Mesh cube_grid(uint32_t n);                         // subdivided cube surface, n x n per side

// Voxels added in random order with probability `fill`, each kept only if the surface stays
// a 2-manifold. Tunnels give genus, separate clusters give components.
Mesh random_voxels(std::mt19937& rng, uint32_t box, double fill);
// Voxel growth from one cell: `count` voxels, each adjacent to the cluster.
Mesh random_growth(std::mt19937& rng, uint32_t box, uint32_t count);

// Deletes each face with probability `p`, then splits every vertex whose remaining faces form
// several fans. Vertices left without faces stay as isolated vertices.
Mesh delete_faces(std::mt19937& rng, const Mesh& m, double p);
// Splits non-manifold vertices into one copy per fan (no faces removed).
Mesh split_fans(const Mesh& m);
// Splits each quad with probability p into two triangles along a random diagonal (a polygon
// mesh with the same surface).
Mesh split_quads(std::mt19937& rng, const Mesh& m, double p);
// Disjoint union.
Mesh merge(const std::vector<Mesh>& parts);
// Random vertex permutation, face order and corner rotation; same surface.
Mesh relabel(std::mt19937& rng, const Mesh& m);

// Named meshes of every kind a codec must take: tori, open grids, holes, many components,
// triangles with quads, voxel solids, isolated vertices, hexagons.
std::vector<std::pair<std::string, Mesh>> every_kind_of_mesh(std::mt19937& rng);

}  // namespace quadzip::gen
