// Topology statistics of an arbitrary polygon mesh (`quadzip info`). Definitions follow
// ../shared/tools/mesh_stats.py so that the corpus manifest cross-checks them (docs/ALGORITHM.md):
// components connect faces through shared vertices; boundary loops are connected pieces of
// the graph of one-face edges; chi = V_referenced - E + F.
#include <algorithm>
#include <map>
#include <numeric>

#include "connectivity/edge_table.h"
#include "quadzip/analysis.h"

namespace quadzip {
namespace {

struct UnionFind {
  std::vector<uint32_t> p;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0u); }
  uint32_t find(uint32_t a) {
    while (p[a] != a) a = p[a] = p[p[a]];
    return a;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) p[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

TopologyReport analyze(const Mesh& m) {
  TopologyReport r;
  const size_t nv = m.vertex_count(), nf = m.face_count();
  r.vertices = nv;
  r.faces = nf;
  std::map<uint32_t, size_t> hist;
  std::vector<uint8_t> good(nf, 1);  // faces whose indices are all valid
  for (size_t f = 0; f < nf; ++f) {
    auto c = m.face(f);
    ++hist[static_cast<uint32_t>(c.size())];
    for (uint32_t v : c)
      if (v >= nv) ++r.bad_indices, good[f] = 0;
    if (!good[f]) continue;
    for (size_t i = 0; i < c.size(); ++i)
      if (std::find(c.begin() + i + 1, c.end(), c[i]) != c.end()) {
        ++r.degenerate_faces;
        break;
      }
  }
  r.degree_histogram.assign(hist.begin(), hist.end());

  // Half-edges (corner index = position in face_indices) keyed by undirected vertex pair.
  struct Half {
    uint64_t key;
    uint32_t corner;
    bool forward;  // a < b along the face
  };
  std::vector<Half> halves;
  halves.reserve(m.face_indices.size());
  auto next_corner = [&](size_t f, uint32_t c) {
    return c + 1 == m.face_offsets[f + 1] ? m.face_offsets[f] : c + 1;
  };
  std::vector<uint32_t> face_of(m.face_indices.size(), 0);
  UnionFind verts(nv);
  std::vector<uint8_t> referenced(nv, 0);
  for (size_t f = 0; f < nf; ++f) {
    if (!good[f]) continue;
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      face_of[c] = static_cast<uint32_t>(f);
      const uint32_t a = m.face_indices[c], b = m.face_indices[next_corner(f, c)];
      referenced[a] = 1;
      verts.unite(a, m.face_indices[m.face_offsets[f]]);
      if (a == b) continue;
      halves.push_back({uint64_t{std::min(a, b)} << 32 | std::max(a, b), c, a < b});
    }
  }
  std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
    return x.key != y.key ? x.key < y.key : x.corner < y.corner;
  });

  UnionFind border(nv), corners(m.face_indices.size());
  std::vector<uint8_t> on_border(nv, 0);
  auto corner_at = [&](uint32_t c, uint32_t v) {  // the corner of c's face at vertex v
    return m.face_indices[c] == v ? c : next_corner(face_of[c], c);
  };
  std::vector<long long> comp_e(nv, 0), comp_b(nv, 0);
  for (size_t i = 0; i < halves.size();) {
    size_t j = i;
    while (j < halves.size() && halves[j].key == halves[i].key) ++j;
    const uint32_t a = static_cast<uint32_t>(halves[i].key >> 32);
    const uint32_t b = static_cast<uint32_t>(halves[i].key);
    ++r.edges;
    ++comp_e[verts.find(a)];
    const size_t n = j - i;
    if (n == 1) {
      border.unite(a, b);
      on_border[a] = on_border[b] = 1;
    } else if (n > 2) {
      ++r.non_manifold_edges;
    } else {
      if (halves[i].forward == halves[i + 1].forward) ++r.inconsistent_edges;
      const uint32_t c1 = halves[i].corner, c2 = halves[i + 1].corner;
      corners.unite(corner_at(c1, a), corner_at(c2, a));
      corners.unite(corner_at(c1, b), corner_at(c2, b));
    }
    i = j;
  }
  // Fans per vertex: distinct corner classes among its corners.
  std::vector<uint32_t> first_fan(nv, 0xffffffffu);
  std::vector<uint8_t> nonmanifold(nv, 0);
  for (size_t f = 0; f < nf; ++f) {
    if (!good[f]) continue;
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      const uint32_t v = m.face_indices[c], fan = corners.find(c);
      if (first_fan[v] == 0xffffffffu) first_fan[v] = fan;
      else if (first_fan[v] != fan) nonmanifold[v] = 1;
    }
  }
  std::vector<long long> comp_v(nv, 0), comp_f(nv, 0);
  std::vector<uint8_t> loop_seen(nv, 0);
  for (uint32_t v = 0; v < nv; ++v) {
    r.non_manifold_vertices += nonmanifold[v];
    if (!referenced[v]) continue;
    ++r.referenced_vertices;
    ++comp_v[verts.find(v)];
    if (on_border[v] && !loop_seen[border.find(v)]) {
      loop_seen[border.find(v)] = 1;
      ++r.boundary_loops;
      ++comp_b[verts.find(v)];
    }
  }
  std::vector<uint8_t> comp_seen(nv, 0);
  std::vector<uint32_t> comp_order;
  for (size_t f = 0; f < nf; ++f) {
    if (!good[f] || m.face_degree(f) == 0) continue;
    const uint32_t root = verts.find(m.face_indices[m.face_offsets[f]]);
    ++comp_f[root];
    if (!comp_seen[root]) comp_seen[root] = 1, comp_order.push_back(root);
  }
  r.components = comp_order.size();
  r.euler_characteristic = static_cast<long long>(r.referenced_vertices) -
                           static_cast<long long>(r.edges) + static_cast<long long>(nf);
  for (uint32_t c : comp_order) {
    const long long chi = comp_v[c] - comp_e[c] + comp_f[c];
    const double g = (2.0 - double(chi) - double(comp_b[c])) / 2.0;
    r.component_genus.push_back(g);
    r.genus += g;
  }
  auto t = conn::build_edge_table(m);
  r.codec_ready = t.ok();
  if (!t.ok()) r.codec_problem = t.status().message;
  return r;
}

}  // namespace quadzip
