#include "random_meshes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "connectivity/edge_table.h"

namespace quadzip::gen {

Mesh make_mesh(uint32_t nv, const Faces& faces) {
  Mesh m;
  m.positions.resize(3ull * nv);
  for (uint32_t v = 0; v < nv; ++v)
    for (int a = 0; a < 3; ++a) m.positions[3 * v + a] = float(v) * 0.5f + float(a) * 0.25f;
  for (const auto& f : faces) m.add_face(f);
  return m;
}

Mesh torus_grid(uint32_t m, uint32_t n) {
  Faces f;
  auto id = [&](uint32_t i, uint32_t j) { return (i % m) * n + (j % n); };
  for (uint32_t i = 0; i < m; ++i)
    for (uint32_t j = 0; j < n; ++j) f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return make_mesh(m * n, f);
}

Mesh jittered_torus(std::mt19937& rng, uint32_t n, double jitter) {
  Mesh m = torus_grid(n, n);
  std::uniform_real_distribution<double> move(-jitter, jitter);
  const double tau = 6.283185307179586, edge = tau * 3 / n;
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t j = 0; j < n; ++j) {
      const double u = tau * i / n, v = tau * j / n, ring = 3 + std::cos(v);
      const double p[3] = {ring * std::cos(u), ring * std::sin(u), std::sin(v)};
      for (int k = 0; k < 3; ++k) m.positions[3 * (size_t{i} * n + j) + k] = float(p[k] + edge * move(rng));
    }
  return m;
}

Mesh surface_jittered_torus(std::mt19937& rng, uint32_t n, double jitter) {
  Mesh m = torus_grid(n, n);
  std::uniform_real_distribution<double> move(-jitter, jitter);
  const double tau = 6.283185307179586;
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t j = 0; j < n; ++j) {
      const double u = tau * (i + move(rng)) / n, v = tau * (j + move(rng)) / n, ring = 3 + std::cos(v);
      const double p[3] = {ring * std::cos(u), ring * std::sin(u), std::sin(v)};
      for (int k = 0; k < 3; ++k) m.positions[3 * (size_t{i} * n + j) + k] = float(p[k]);
    }
  return m;
}

Mesh tube(uint32_t around, uint32_t along) {
  Faces f;
  auto id = [&](uint32_t i, uint32_t j) { return i * around + (j % around); };
  for (uint32_t i = 0; i < along; ++i)
    for (uint32_t j = 0; j < around; ++j) f.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
  return make_mesh((along + 1) * around, f);
}

Mesh plane_grid(uint32_t m, uint32_t n) {
  Faces f;
  auto id = [&](uint32_t i, uint32_t j) { return i * (n + 1) + j; };
  for (uint32_t i = 0; i < m; ++i)
    for (uint32_t j = 0; j < n; ++j) f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return make_mesh((m + 1) * (n + 1), f);
}

namespace {

// Boundary quads of a voxel set, outward oriented, on a compacted vertex numbering.
struct VoxelSurface {
  uint32_t box;
  std::vector<uint8_t> cell;
  explicit VoxelSurface(uint32_t b) : box(b), cell(size_t(b) * b * b, 0) {}
  bool at(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= int(box) || j >= int(box) || k >= int(box)) return false;
    return cell[(size_t(k) * box + j) * box + i] != 0;
  }
  Mesh mesh() const {
    Faces faces;
    std::map<uint64_t, uint32_t> ids;
    auto vid = [&](int x, int y, int z) {
      const uint64_t key = (uint64_t(z) * (box + 1) + y) * (box + 1) + x;
      auto [it, fresh] = ids.emplace(key, uint32_t(ids.size()));
      return it->second;
    };
    const int axes[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int k = 0; k < int(box); ++k)
      for (int j = 0; j < int(box); ++j)
        for (int i = 0; i < int(box); ++i) {
          if (!at(i, j, k)) continue;
          for (int d = 0; d < 3; ++d)
            for (int side = 0; side < 2; ++side) {
              const int* n = axes[d];
              const int s = side ? 1 : -1;
              if (at(i + s * n[0], j + s * n[1], k + s * n[2])) continue;
              const int* u = axes[(d + 1) % 3];
              const int* w = axes[(d + 2) % 3];
              int a[3] = {i + side * n[0], j + side * n[1], k + side * n[2]};
              auto P = [&](int du, int dw) {
                return vid(a[0] + du * u[0] + dw * w[0], a[1] + du * u[1] + dw * w[1],
                           a[2] + du * u[2] + dw * w[2]);
              };
              std::vector<uint32_t> q = {P(0, 0), P(1, 0), P(1, 1), P(0, 1)};
              if (!side) std::reverse(q.begin(), q.end());
              faces.push_back(q);
            }
        }
    return make_mesh(uint32_t(ids.size()), faces);
  }
  bool manifold() const {
    Mesh m = mesh();
    return conn::build_edge_table(m).ok();
  }
};

}  // namespace

Mesh cube_grid(uint32_t n) {
  // The surface of one voxel refined n x n per side: an n^3 block's boundary.
  VoxelSurface s(n);
  std::fill(s.cell.begin(), s.cell.end(), 1);
  return s.mesh();
}

Mesh random_voxels(std::mt19937& rng, uint32_t box, double fill) {
  VoxelSurface s(box);
  std::vector<uint32_t> order(s.cell.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  std::bernoulli_distribution take(fill);
  for (uint32_t c : order) {
    if (!take(rng)) continue;
    s.cell[c] = 1;
    if (!s.manifold()) s.cell[c] = 0;
  }
  return s.mesh();
}

Mesh random_growth(std::mt19937& rng, uint32_t box, uint32_t count) {
  VoxelSurface s(box);
  const int c = int(box / 2);
  s.cell[(size_t(c) * box + c) * box + c] = 1;
  std::uniform_int_distribution<uint32_t> pick(0, uint32_t(s.cell.size()) - 1);
  const int nb[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (uint32_t added = 1, tries = 0; added < count && tries < 200 * count; ++tries) {
    const uint32_t x = pick(rng);
    if (s.cell[x]) continue;
    const int i = int(x % box), j = int(x / box % box), k = int(x / box / box);
    bool adjacent = false;
    for (auto& d : nb) adjacent |= s.at(i + d[0], j + d[1], k + d[2]);
    if (!adjacent) continue;
    s.cell[x] = 1;
    if (s.manifold()) ++added; else s.cell[x] = 0;
  }
  return s.mesh();
}

Mesh split_fans(const Mesh& m) {
  // Union corners across every edge shared by two faces, then give each extra fan of a vertex
  // a copy of the vertex.
  const size_t nc = m.face_indices.size();
  std::vector<uint32_t> parent(nc), face_of(nc);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  auto nextc = [&](uint32_t c) {
    const uint32_t f = face_of[c];
    return c + 1 == m.face_offsets[f + 1] ? m.face_offsets[f] : c + 1;
  };
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> directed;
  for (uint32_t f = 0; f < m.face_count(); ++f)
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) face_of[c] = f;
  for (uint32_t c = 0; c < nc; ++c) directed[{m.face_indices[c], m.face_indices[nextc(c)]}] = c;
  for (uint32_t c = 0; c < nc; ++c) {
    auto it = directed.find({m.face_indices[nextc(c)], m.face_indices[c]});
    if (it == directed.end()) continue;
    const uint32_t t = it->second;
    parent[find(c)] = find(nextc(t));    // corners at start(c)
    parent[find(nextc(c))] = find(t);    // corners at end(c)
  }
  Mesh out;
  out.positions = m.positions;
  out.face_offsets = m.face_offsets;
  out.face_indices = m.face_indices;
  std::map<uint32_t, uint32_t> fan_vertex;  // corner class -> vertex id
  std::vector<uint8_t> used(m.vertex_count(), 0);
  for (uint32_t c = 0; c < nc; ++c) {
    const uint32_t v = m.face_indices[c], cls = find(c);
    auto it = fan_vertex.find(cls);
    if (it == fan_vertex.end()) {
      uint32_t id = v;
      if (used[v]) {
        id = uint32_t(out.positions.size() / 3);
        for (int a = 0; a < 3; ++a) out.positions.push_back(m.positions[3 * v + a]);
      }
      used[v] = 1;
      it = fan_vertex.emplace(cls, id).first;
    }
    out.face_indices[c] = it->second;
  }
  return out;
}

Mesh delete_faces(std::mt19937& rng, const Mesh& m, double p) {
  std::bernoulli_distribution drop(p);
  Mesh kept;
  kept.positions = m.positions;
  for (size_t f = 0; f < m.face_count(); ++f)
    if (!drop(rng)) kept.add_face(m.face(f));
  return split_fans(kept);
}

Mesh split_quads(std::mt19937& rng, const Mesh& m, double p) {
  std::bernoulli_distribution split(p);
  Mesh out;
  out.positions = m.positions;
  for (size_t f = 0; f < m.face_count(); ++f) {
    auto c = m.face(f);
    if (c.size() != 4 || !split(rng)) {
      out.add_face(c);
      continue;
    }
    const uint32_t r = rng() & 1;  // diagonal 0-2 or 1-3
    const uint32_t a = c[r], b = c[r + 1], d = c[(r + 2) % 4], e = c[(r + 3) % 4];
    out.add_face(std::vector<uint32_t>{a, b, d});
    out.add_face(std::vector<uint32_t>{a, d, e});
  }
  return out;
}

Mesh merge(const std::vector<Mesh>& parts) {
  Mesh out;
  for (const Mesh& p : parts) {
    const uint32_t base = uint32_t(out.vertex_count());
    out.positions.insert(out.positions.end(), p.positions.begin(), p.positions.end());
    for (size_t f = 0; f < p.face_count(); ++f) {
      std::vector<uint32_t> c(p.face(f).begin(), p.face(f).end());
      for (uint32_t& v : c) v += base;
      out.add_face(c);
    }
  }
  return out;
}

Mesh relabel(std::mt19937& rng, const Mesh& m) {
  const uint32_t nv = uint32_t(m.vertex_count());
  std::vector<uint32_t> perm(nv), order(m.face_count());
  std::iota(perm.begin(), perm.end(), 0u);
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::shuffle(order.begin(), order.end(), rng);
  Mesh out;
  out.positions.resize(m.positions.size());
  for (uint32_t v = 0; v < nv; ++v)
    for (int a = 0; a < 3; ++a) out.positions[3 * perm[v] + a] = m.positions[3 * v + a];
  for (uint32_t f : order) {
    auto c = m.face(f);
    std::vector<uint32_t> r(c.size());
    const size_t rot = std::uniform_int_distribution<size_t>(0, c.size() - 1)(rng);
    for (size_t i = 0; i < c.size(); ++i) r[i] = perm[c[(i + rot) % c.size()]];
    out.add_face(r);
  }
  return out;
}

std::vector<std::pair<std::string, Mesh>> every_kind_of_mesh(std::mt19937& rng) {
  std::vector<std::pair<std::string, Mesh>> meshes;
  meshes.push_back({"torus", torus_grid(40, 30)});
  meshes.push_back({"plane", plane_grid(37, 23)});
  meshes.push_back({"cube", cube_grid(12)});
  meshes.push_back({"holed torus", delete_faces(rng, torus_grid(36, 36), 0.05)});
  meshes.push_back({"triangles and quads", relabel(rng, split_quads(rng, torus_grid(30, 30), 0.3))});
  {
    // Side by side: the generators put vertex i of each at the same place, which would weld.
    std::vector<Mesh> parts = {torus_grid(10, 8), plane_grid(9, 9), cube_grid(5), tube(12, 7),
                               torus_grid(4, 3)};
    for (size_t i = 0; i < parts.size(); ++i)
      for (size_t k = 0; k < parts[i].positions.size(); k += 3) parts[i].positions[k] += 10.0f * float(i);
    meshes.push_back({"components", merge(parts)});
  }
  meshes.push_back({"voxels", random_voxels(rng, 9, 0.45)});
  Mesh isolated = relabel(rng, torus_grid(24, 20));
  for (int i = 0; i < 17; ++i) isolated.positions.insert(isolated.positions.end(), {float(i), 0.5f, -2.0f});
  meshes.push_back({"isolated vertices", isolated});
  // N-gons: pairs of quads merged into hexagons along a row.
  Mesh hexes = plane_grid(20, 20);
  {
    Mesh out;
    out.positions = hexes.positions;
    out.face_offsets.push_back(0);
    for (uint32_t f = 0; f < hexes.face_count(); ++f) {
      const auto a = hexes.face(f);
      if (f % 40 < 20 && f % 2 == 0 && f + 1 < hexes.face_count()) {
        const auto b = hexes.face(f + 1);  // the next quad of the row shares a[2]-a[3] = b[1]-b[0]
        out.face_indices.insert(out.face_indices.end(), {a[0], a[1], b[1], b[2], b[3], b[0]});
        ++f;
      } else {
        out.face_indices.insert(out.face_indices.end(), a.begin(), a.end());
      }
      out.face_offsets.push_back(uint32_t(out.face_indices.size()));
    }
    meshes.push_back({"hexagons", out});
  }
  return meshes;
}

}  // namespace quadzip::gen
