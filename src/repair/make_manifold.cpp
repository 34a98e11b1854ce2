#include "repair/make_manifold.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <unordered_map>

#include "connectivity/edge_table.h"
#include "core/byte_io.h"
#include "core/face_match.h"
#include "core/status.h"

namespace quadzip::repair {

namespace {

constexpr uint32_t kNone = 0xffffffffu;
// Faces cut loose one by one when splitting fans was not enough (a face named by the codec's
// check); each round is linear, so the bound keeps the worst case at a few seconds.
constexpr size_t kMaxDetachRounds = 256;

uint32_t find(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

Result<Pieces> make_manifold(const Mesh& in) {
  const size_t nv = in.vertex_count(), nf = in.face_count();
  if (nv >= kNone / 2 || in.face_indices.size() >= kNone / 2) return make_error(Error::kTooLarge, "mesh too large for 32-bit ids");
  Pieces out;
  // 1. Faces the codec cannot hold at all are kept out and stored as they are.
  std::vector<uint32_t> kept, offsets{0}, vertex;  // kept faces' corners, over input vertices
  {
    std::vector<uint32_t> stamp(nv, kNone);
    // Kept faces by their sorted corners' hash, for repeats (a face whose corners run as a
    // kept face's do, either way round, from any corner).
    std::unordered_multimap<uint64_t, uint32_t> by_corners;
    std::vector<uint32_t> scratch;
    for (uint32_t f = 0; f < nf; ++f) {
      const auto c = in.face(f);
      bool ok = c.size() >= 3;
      for (uint32_t v : c) {
        if (v >= nv) {
          Status s = make_error(Error::kBadIndex, "face " + std::to_string(f + 1) + " references vertex " +
                                                      std::to_string(uint64_t{v} + 1) + " but the mesh has " +
                                                      std::to_string(nv) + " vertices");
          s.face = f;
          return s;
        }
        ok = ok && stamp[v] != f;
        stamp[v] = f;
      }
      if (!ok) {
        out.kept_out.push_back(f);
        continue;
      }
      const uint64_t h = core::corner_set_hash(c, scratch);
      const auto [lo, hi] = by_corners.equal_range(h);
      const auto first =
          std::find_if(lo, hi, [&](const auto& e) { return core::match_face(c, in.face(e.second)).has_value(); });
      if (first != hi) {
        out.repeats.push_back({f, first->second});
        continue;
      }
      by_corners.emplace(h, f);
      kept.push_back(f);
      vertex.insert(vertex.end(), c.begin(), c.end());
      offsets.push_back(uint32_t(vertex.size()));
    }
  }
  const uint32_t nk = uint32_t(kept.size()), nc = uint32_t(vertex.size());
  std::vector<uint32_t> face_of(nc);
  for (uint32_t k = 0; k < nk; ++k)
    for (uint32_t c = offsets[k]; c < offsets[k + 1]; ++c) face_of[c] = k;
  const auto next = [&](uint32_t c) { return c + 1 == offsets[face_of[c] + 1] ? offsets[face_of[c]] : c + 1; };

  // 2. Edges with exactly two faces can join them; others (borders, more than two faces) never do.
  std::vector<uint32_t> link(nc, kNone);
  std::vector<uint8_t> same(nc, 0);  // the two faces run the edge the same way
  {
    std::vector<std::pair<uint64_t, uint32_t>> edges(nc);
    for (uint32_t c = 0; c < nc; ++c) {
      const uint32_t u = vertex[c], w = vertex[next(c)];
      edges[c] = {uint64_t{std::min(u, w)} << 32 | std::max(u, w), c};
    }
    std::sort(edges.begin(), edges.end());
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && edges[j].first == edges[i].first) ++j;
      if (j - i == 2) {
        const uint32_t a = edges[i].second, b = edges[i + 1].second;
        link[a] = b, link[b] = a;
        same[a] = same[b] = vertex[a] == vertex[b];
      }
      i = j;
    }
  }

  std::vector<uint8_t> detached(nk, 0);
  for (size_t round = 0; round <= kMaxDetachRounds; ++round) {
    const auto joins = [&](uint32_t c) { return link[c] != kNone && !detached[face_of[c]] && !detached[face_of[link[c]]]; };
    // 3. Orientation: flood over joining edges; a face reached both ways (a Moebius band)
    // cuts the edge where the conflict shows.
    std::vector<uint8_t> flip(nk, 2), cut(nc, 0);
    std::vector<uint32_t> queue;
    for (uint32_t s = 0; s < nk; ++s) {
      if (flip[s] != 2) continue;
      flip[s] = 0;
      queue.assign(1, s);
      while (!queue.empty()) {
        const uint32_t g = queue.back();
        queue.pop_back();
        for (uint32_t c = offsets[g]; c < offsets[g + 1]; ++c) {
          if (!joins(c) || cut[c]) continue;
          const uint32_t h = face_of[link[c]];
          const uint8_t need = flip[g] ^ same[c];
          if (flip[h] == 2) flip[h] = need, queue.push_back(h);
          else if (flip[h] != need) cut[c] = cut[link[c]] = 1;
        }
      }
    }
    // 4. Fans: corners at a vertex joined across joining edges; one vertex per fan (the first
    // fan keeps the input id, later ones are copies appended after the input vertices).
    std::vector<uint32_t> parent(nc);
    std::iota(parent.begin(), parent.end(), 0u);
    const auto unite = [&](uint32_t a, uint32_t b) { parent[find(parent, a)] = find(parent, b); };
    for (uint32_t c = 0; c < nc; ++c) {
      const uint32_t d = link[c];
      if (!joins(c) || cut[c] || d < c) continue;
      if (vertex[d] == vertex[c]) unite(c, d), unite(next(c), next(d));
      else unite(c, next(d)), unite(next(c), d);
    }
    std::vector<uint32_t> fan_vertex(nc, kNone);
    std::vector<uint8_t> taken(nv, 0);
    out.original.resize(nv);
    std::iota(out.original.begin(), out.original.end(), 0u);
    Mesh& m = out.mesh;
    m = Mesh{};
    m.positions = in.positions;
    m.face_offsets.assign(1, 0);
    m.face_indices.resize(nc);
    for (uint32_t c = 0; c < nc; ++c) {
      const uint32_t r = find(parent, c), v = vertex[c];
      if (fan_vertex[r] == kNone) {
        if (!taken[v]) {
          taken[v] = 1, fan_vertex[r] = v;
        } else {
          fan_vertex[r] = uint32_t(out.original.size());
          out.original.push_back(v);
          m.positions.insert(m.positions.end(), in.positions.begin() + 3 * size_t{v}, in.positions.begin() + 3 * size_t{v} + 3);
        }
      }
    }
    out.flipped.assign(nk, 0);
    for (uint32_t k = 0; k < nk; ++k) {
      const uint32_t start = offsets[k], deg = offsets[k + 1] - start;
      out.flipped[k] = flip[k];
      for (uint32_t j = 0; j < deg; ++j) {
        // A turned face keeps its first corner and lists the others backwards.
        const uint32_t c = start + (flip[k] ? (deg - j) % deg : j);
        m.face_indices[start + j] = fan_vertex[find(parent, c)];
      }
      m.face_offsets.push_back(offsets[k + 1]);
    }
    if (nk == 0) m.face_offsets.clear();
    out.input_face = kept;
    out.detached_faces = size_t(std::count(detached.begin(), detached.end(), 1));
    // 5. The codec's own check decides; a face it names is cut loose and the cuts redone.
    auto table = conn::build_edge_table(m);
    if (table.ok()) return out;
    const Status& s = table.status();
    const bool cuttable = s.code == Error::kNonManifoldEdge || s.code == Error::kInconsistentOrientation ||
                          s.code == Error::kNonManifoldVertex;
    if (!cuttable || s.face < 0 || size_t(s.face) >= nk || detached[size_t(s.face)]) return s;
    detached[size_t(s.face)] = 1;
  }
  return make_error(Error::kNonManifoldEdge, "more than " + std::to_string(kMaxDetachRounds) +
                                                 " faces would have to be cut loose to make the mesh manifold");
}

}  // namespace quadzip::repair
