// The thesis's conversion of a polygon mesh to a quad mesh (section 4.1.1): every face of
// degree k becomes k quads joining its centre to the midpoints of its edges. The result has
// V + E + F vertices (the original ones first, then one per undirected edge in order of first
// use, then one per face) and sum(deg) quads, each oriented like the face it came from.
#include <algorithm>

#include "core/status.h"
#include "quadzip/analysis.h"

namespace quadzip {

Result<Mesh> quadify(const Mesh& m) {
  const size_t nv = m.vertex_count(), nf = m.face_count();
  for (size_t f = 0; f < nf; ++f)
    for (uint32_t v : m.face(f))
      if (v >= nv) {
        Status s = make_error(Error::kBadIndex, "face " + std::to_string(f + 1) +
                                                    " references vertex " + std::to_string(v + 1) +
                                                    " but the mesh has " + std::to_string(nv));
        s.face = int64_t(f);
        return s;
      }
  // Undirected edges numbered in order of first use: sort (key, corner) pairs once.
  struct Use {
    uint64_t key;
    uint32_t corner;
  };
  std::vector<Use> uses;
  uses.reserve(m.face_indices.size());
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t b = m.face_offsets[f], k = m.face_degree(f);
    for (uint32_t i = 0; i < k; ++i) {
      const uint32_t a = m.face_indices[b + i], c = m.face_indices[b + (i + 1) % k];
      uses.push_back({uint64_t{std::min(a, c)} << 32 | std::max(a, c), b + i});
    }
  }
  std::vector<Use> sorted = uses;
  std::sort(sorted.begin(), sorted.end(), [](const Use& x, const Use& y) {
    return x.key != y.key ? x.key < y.key : x.corner < y.corner;
  });
  // Edge id of each corner's outgoing edge, ids by first use (smallest corner of the edge).
  std::vector<uint32_t> first_corner;  // per sorted group
  std::vector<uint32_t> edge_of(uses.size());
  std::vector<std::pair<uint32_t, uint32_t>> groups;  // (first corner, group index)
  for (size_t i = 0; i < sorted.size();) {
    size_t j = i;
    while (j < sorted.size() && sorted[j].key == sorted[i].key) ++j;
    groups.emplace_back(sorted[i].corner, uint32_t(groups.size()));
    for (size_t x = i; x < j; ++x) edge_of[sorted[x].corner] = uint32_t(groups.size() - 1);
    i = j;
  }
  std::sort(groups.begin(), groups.end());
  std::vector<uint32_t> rank(groups.size());
  for (uint32_t r = 0; r < groups.size(); ++r) rank[groups[r].second] = r;
  const size_t ne = groups.size();
  if (nv + ne + nf >= 0xffffffffu) return make_error(Error::kTooLarge, "quadified mesh too large");

  Mesh out;
  out.positions.resize(3 * (nv + ne + nf));
  std::copy(m.positions.begin(), m.positions.end(), out.positions.begin());
  std::vector<uint8_t> placed(ne, 0);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t b = m.face_offsets[f], k = m.face_degree(f);
    double centre[3] = {0, 0, 0};
    for (uint32_t i = 0; i < k; ++i) {
      const uint32_t a = m.face_indices[b + i], c = m.face_indices[b + (i + 1) % k];
      for (int d = 0; d < 3; ++d) centre[d] += m.positions[3 * size_t{a} + d];
      const uint32_t e = rank[edge_of[b + i]];
      if (!placed[e]) {
        placed[e] = 1;
        for (int d = 0; d < 3; ++d)
          out.positions[3 * (nv + e) + d] =
              float((double(m.positions[3 * size_t{a} + d]) + m.positions[3 * size_t{c} + d]) / 2);
      }
    }
    for (int d = 0; d < 3; ++d) out.positions[3 * (nv + ne + f) + d] = float(centre[d] / k);
  }
  out.face_offsets.reserve(m.face_indices.size() + 1);
  out.face_offsets.push_back(0);
  out.face_indices.reserve(4 * m.face_indices.size());
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t b = m.face_offsets[f], k = m.face_degree(f);
    const uint32_t c = uint32_t(nv + ne + f);
    for (uint32_t i = 0; i < k; ++i) {
      const uint32_t mid_next = uint32_t(nv + rank[edge_of[b + i]]);
      const uint32_t mid_prev = uint32_t(nv + rank[edge_of[b + (i + k - 1) % k]]);
      const uint32_t q[4] = {m.face_indices[b + i], mid_next, c, mid_prev};
      out.add_face(q);
    }
  }
  return out;
}

}  // namespace quadzip
