// Benchmark meshes made in process, so that 20M-quad runs need no 8 GB OBJ text: the irregular
// torus of ../shared/tools/gen_quads.py's `irrtorus M N --jitter 0.2 --shuffle` rebuilt from its
// description (an M x N torus grid, each quad split by a random diagonal, each triangle split
// into three quads at its centroid and edge midpoints: 6MN quads, valences 3 to 10), with the
// vertices, faces and corner rotations shuffled.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "quadzip/quadzip.h"

namespace quadzip::bench {

inline Mesh irregular_torus(uint32_t M, uint32_t N, double jitter = 0.2, uint32_t seed = 1) {
  std::mt19937_64 rng(seed);
  const uint64_t mn = uint64_t{M} * N;
  // Vertex ids: grid (i, j) -> i + M j; edge midpoints: horizontal, vertical, diagonal of quad
  // (i, j) at mn + (0, 1, 2) mn + i + M j; centroids of the two triangles of quad (i, j) after.
  const uint64_t nv = mn + 3 * mn + 2 * mn;
  std::vector<double> p(3 * nv);
  auto grid = [&](uint32_t i, uint32_t j) { return uint32_t((i % M) + uint64_t{M} * (j % N)); };
  for (uint32_t j = 0; j < N; ++j)
    for (uint32_t i = 0; i < M; ++i) {
      const double a = 2 * M_PI * i / M, b = 2 * M_PI * j / N, r = 1 + 0.4 * std::cos(b);
      const uint32_t v = grid(i, j);
      p[3 * v] = r * std::cos(a), p[3 * v + 1] = r * std::sin(a), p[3 * v + 2] = 0.4 * std::sin(b);
    }
  auto mid = [&](uint64_t out, uint32_t a, uint32_t b) {
    for (int k = 0; k < 3; ++k) p[3 * out + k] = (p[3 * size_t{a} + k] + p[3 * size_t{b} + k]) / 2;
  };
  std::vector<uint8_t> diag(mn);
  for (auto& d : diag) d = rng() & 1;
  Mesh m;
  m.face_indices.reserve(4 * 6 * mn);
  std::vector<uint32_t> tri_corners;
  for (uint32_t j = 0; j < N; ++j)
    for (uint32_t i = 0; i < M; ++i) {
      const uint64_t q = i + uint64_t{M} * j;
      const uint32_t a = grid(i, j), b = grid(i + 1, j), c = grid(i + 1, j + 1), d = grid(i, j + 1);
      const uint32_t hab = uint32_t(mn + q), hdc = uint32_t(mn + grid(i, j + 1)),
                     vad = uint32_t(2 * mn + q), vbc = uint32_t(2 * mn + grid(i + 1, j)),
                     dg = uint32_t(3 * mn + q);
      mid(hab, a, b), mid(vad, a, d);
      if (diag[q]) mid(dg, b, d); else mid(dg, a, c);
      // Each triangle (x, y, z) with midpoints mxy, myz, mzx and centroid g makes three quads.
      auto triangle = [&](uint32_t x, uint32_t y, uint32_t z, uint32_t mxy, uint32_t myz, uint32_t mzx, uint32_t g) {
        for (int k = 0; k < 3; ++k)
          p[3 * size_t{g} + k] = (p[3 * size_t{x} + k] + p[3 * size_t{y} + k] + p[3 * size_t{z} + k]) / 3;
        for (uint32_t f : {x, mxy, g, mzx, y, myz, g, mxy, z, mzx, g, myz}) m.face_indices.push_back(f);
      };
      const uint32_t g0 = uint32_t(4 * mn + 2 * q), g1 = g0 + 1;
      if (diag[q]) {  // b-d: (a, b, d) and (b, c, d)
        triangle(a, b, d, hab, dg, vad, g0);
        triangle(b, c, d, vbc, hdc, dg, g1);
      } else {        // a-c: (a, b, c) and (a, c, d)
        triangle(a, b, c, hab, vbc, dg, g0);
        triangle(a, c, d, dg, hdc, vad, g1);
      }
    }
  // Jitter: a fraction of the mean edge length of the final mesh (about 2 pi / (2 M)).
  const double edge = 2 * M_PI * 1.2 / (2.0 * M);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double& x : p) x += jitter * edge * u(rng);
  // Shuffle: vertex ids, face order, each face's first corner.
  std::vector<uint32_t> perm(nv);
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), rng);
  m.positions.resize(3 * nv);
  for (uint64_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) m.positions[3 * size_t{perm[v]} + k] = float(p[3 * v + k]);
  const size_t nf = m.face_indices.size() / 4;
  std::vector<uint32_t> order(nf);
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<uint32_t> faces(m.face_indices.size());
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t src = order[f], rot = uint32_t(rng() & 3);
    for (uint32_t k = 0; k < 4; ++k) faces[4 * f + k] = perm[m.face_indices[4 * size_t{src} + (k + rot) % 4]];
  }
  m.face_indices = std::move(faces);
  m.face_offsets.resize(nf + 1);
  for (size_t f = 0; f <= nf; ++f) m.face_offsets[f] = uint32_t(4 * f);
  return m;
}

}  // namespace quadzip::bench
