// Edge Table construction (thesis 4.2.1, Algorithm 1, made precise in design/connectivity.md
// 1.1 and 6). Linear time: twins are found through a per-vertex list of outgoing half-edges
// (a CSR array), not a hash map, so the cost is O(sum of valence^2) which is O(F) for meshes
// of bounded valence and stays fast on the valence-360 poles of real data.
#include "connectivity/edge_table.h"

#include <algorithm>
#include <string>

#include "core/status.h"
#include "core/poles.h"
#include "connectivity/edge_table_testing.h"  // build_table

namespace quadzip::conn {
namespace {

constexpr uint32_t kNoFace = 0xffffffffu;

constexpr uint32_t kNone = 0xffffffffu;

std::string vtx(uint32_t v) { return std::to_string(v + 1); }
std::string fc(uint32_t f) { return std::to_string(f + 1); }

Status face_error(Error code, uint32_t face, std::string msg, std::string hint = {}) {
  Status s = make_error(code, std::move(msg));
  s.face = face;
  s.hint = std::move(hint);
  return s;
}

// The twins of a manifold in one pass over buckets: each half-edge u -> v goes to the bucket of
// min(u, v), so an edge's two halves meet in one small bucket, and the buckets are read in
// order (the search from both end vertices below reads two random buckets per half-edge: 3-4x
// slower on shuffled meshes). Returns false on anything but a manifold pairing (an edge with
// more than two half-edges, or two running the same way), for the search below to find and name
// the first offender; O is then undefined.
template <class EndOf>
bool pair_in_lower_buckets(const uint32_t* E, uint32_t nh, size_t nv, EndOf&& end_of, std::vector<uint32_t>& O) {
  constexpr uint32_t kBackward = 0x80000000u;  // half-edge ids are below 2^30
  struct Entry {
    uint32_t hi, half;  // half: the half-edge, kBackward set if it runs from hi to the bucket's vertex
  };
  std::vector<uint32_t> start(nv + 1, 0);
  for (uint32_t h = 0; h < nh; ++h) ++start[std::min(E[h], end_of(h)) + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<Entry> bucket(nh);
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t h = 0; h < nh; ++h) {
      const uint32_t u = E[h], v = end_of(h);
      bucket[fill[std::min(u, v)]++] = u < v ? Entry{v, h} : Entry{u, h | kBackward};
    }
  }
  O.assign(nh, kNone);
  const auto by_hi = [](const Entry& a, const Entry& b) { return a.hi < b.hi; };
  for (size_t v = 0; v < nv; ++v) {
    const uint32_t first = start[v], last = start[v + 1];  // indices: a bucket may be empty
    if (last - first > core::kPoleEntries) {
      std::sort(bucket.begin() + first, bucket.begin() + last, by_hi);
    } else {
      for (uint32_t i = first + 1; i < last; ++i)  // insertion sort: a few entries
        for (uint32_t j = i; j > first && bucket[j].hi < bucket[j - 1].hi; --j) std::swap(bucket[j], bucket[j - 1]);
    }
    for (uint32_t i = first; i < last;) {
      uint32_t j = i + 1;
      while (j < last && bucket[j].hi == bucket[i].hi) ++j;
      if (j - i > 2) return false;
      if (j - i == 2) {
        if ((bucket[i].half ^ bucket[i + 1].half) < kBackward) return false;  // both the same way
        const uint32_t a = bucket[i].half & ~kBackward, b = bucket[i + 1].half & ~kBackward;
        O[a] = b, O[b] = a;
      }
      i = j;
    }
  }
  return true;
}

}  // namespace

Result<EdgeTable> build_edge_table(const Mesh& mesh, bool borrow) { return build_table(mesh, true, borrow); }

Result<EdgeTable> build_table(const Mesh& mesh, bool check_fans, bool borrow) {
  const size_t nv = mesh.vertex_count();
  const size_t nf = mesh.face_count();
  if (nv >= kNone || mesh.face_indices.size() >= kNone / 4)
    return make_error(Error::kTooLarge, "mesh too large for 32-bit ids");

  EdgeTable t;
  t.nv_ = static_cast<uint32_t>(nv);
  for (uint32_t f = 0; f < nf; ++f) {
    auto c = mesh.face(f);
    if (c.size() < 3)
      return face_error(Error::kDegenerateFace, f,
                        "face " + fc(f) + " has " + std::to_string(c.size()) +
                            " corners; a face needs at least 3");
    for (uint32_t v : c)
      if (v >= nv)
        return face_error(Error::kBadIndex, f,
                          "face " + fc(f) + " references vertex " + vtx(v) + " but the mesh has " +
                              std::to_string(nv) + " vertices");
    (c.size() == 4 ? t.quad_input_ : t.poly_input_).push_back(f);
  }
  t.nq_ = static_cast<uint32_t>(t.quad_input_.size());
  t.np_ = static_cast<uint32_t>(t.poly_input_.size());
  // Quads first in the input: the table's faces are in input order, E is the index array.
  const bool in_order = t.nq_ == 0 || t.quad_input_.back() == t.nq_ - 1;
  if (in_order) t.quad_input_ = {};
  t.nreal_ = static_cast<uint32_t>(mesh.face_indices.size());
  t.side_start_.assign(1, 4 * t.nq_);  // absolute: side faces follow the quads
  if (in_order && borrow) {
    t.real_E_ = mesh.face_indices.data();
  } else {
    t.own_E_.reserve(mesh.face_indices.size());
    for (uint32_t q = 0; q < t.nq_; ++q) {
      auto c = mesh.face(t.input_face(FaceId(q)));
      t.own_E_.insert(t.own_E_.end(), c.begin(), c.end());
    }
    for (uint32_t p = 0; p < t.np_; ++p) {
      auto c = mesh.face(t.poly_input_[p]);
      t.own_E_.insert(t.own_E_.end(), c.begin(), c.end());
    }
    t.real_E_ = t.own_E_.data();
  }
  uint32_t side_end = 4 * t.nq_;
  for (uint32_t p = 0; p < t.np_; ++p) {
    const uint32_t k = static_cast<uint32_t>(mesh.face(t.poly_input_[p]).size());
    t.side_of_.insert(t.side_of_.end(), k, p);
    t.side_start_.push_back(side_end += k);
  }
  // Repeated vertices, in input face order so the first offender is named.
  {
    std::vector<uint32_t> seen(nv, kNone);
    for (uint32_t f = 0; f < nf; ++f)
      for (uint32_t v : mesh.face(f)) {
        if (seen[v] == f)
          return face_error(Error::kDegenerateFace, f,
                            "face " + fc(f) + " is degenerate: vertex " + vtx(v) +
                                " appears twice; remove or repair the face");
        seen[v] = f;
      }
  }
  // The input face of a real half-edge, for messages.
  auto input_of = [&](uint32_t h) { return t.input_face(t.face(HalfEdgeId(h))); };

  const uint32_t nh = t.nreal_;
  const uint32_t* E = t.real_E_;
  auto end_of = [&](uint32_t h) { return E[t.next(HalfEdgeId(h)).v]; };  // real half-edges
  if (!pair_in_lower_buckets(E, nh, nv, end_of, t.O_)) {
    // Not a manifold pairing: the exact search, which names the first offending half-edge.
    // Outgoing half-edges of every vertex, grouped by start vertex, each with its end vertex next
    // to it: a twin search then reads one contiguous bucket instead of chasing E for every entry
    // (on shuffled input those were cache misses, 4x slower).
    std::vector<uint32_t> out_start(nv + 1, 0);
    struct Out {
      uint32_t end, half_edge;
    };
    std::vector<Out> out(nh);
    for (uint32_t h = 0; h < nh; ++h) ++out_start[E[h] + 1];
    for (size_t v = 0; v < nv; ++v) out_start[v + 1] += out_start[v];
    {
      std::vector<uint32_t> fill(out_start.begin(), out_start.end() - 1);
      for (uint32_t h = 0; h < nh; ++h) out[fill[E[h]]++] = {end_of(h), h};
    }
    // Each bucket sorted by end vertex: the searches below are O(log valence), so a vertex of a
    // hundred thousand faces (a fan) costs no more per edge than any other.
    const auto by_end = [](const Out& a, const Out& b) { return a.end < b.end || (a.end == b.end && a.half_edge < b.half_edge); };
    for (size_t v = 0; v < nv; ++v)
      if (out_start[v + 1] - out_start[v] > 1) std::sort(out.begin() + out_start[v], out.begin() + out_start[v + 1], by_end);
    // The run of half-edges from u to w in u's bucket.
    const auto run = [&](uint32_t u, uint32_t w) {
      const auto first = out.begin() + out_start[u], last = out.begin() + out_start[u + 1];
      return std::equal_range(first, last, Out{w, 0}, [](const Out& a, const Out& b) { return a.end < b.end; });
    };

    t.O_.assign(nh, kNone);
    for (uint32_t h = 0; h < nh; ++h) {
      // Paired already from its twin's side, whose counts were the mirror image of ours.
      if (t.O_[h] != kNone) continue;
      const uint32_t u = E[h], v = end_of(h);
      const auto forward = run(u, v), backward = run(v, u);
      const uint32_t same = uint32_t(forward.second - forward.first), opposite = uint32_t(backward.second - backward.first);
      const uint32_t twin = opposite ? (backward.second - 1)->half_edge : kNone;
      if (same + opposite > 2)
        return face_error(Error::kNonManifoldEdge, input_of(h),
                          "edge (" + vtx(u) + ", " + vtx(v) + ") of face " + fc(input_of(h)) + " has " +
                              std::to_string(same + opposite) +
                              " faces; the codec needs at most two per edge (non-manifold edge)");
      if (same > 1) {
        // Name both faces; point at the later one (it conflicts with what came before).
        uint32_t other = h;
        for (auto k = forward.first; k != forward.second; ++k)
          if (k->half_edge != h) other = k->half_edge;
        const uint32_t a = std::min(input_of(h), input_of(other)), b = std::max(input_of(h), input_of(other));
        return face_error(Error::kInconsistentOrientation, b,
                          "edge (" + vtx(u) + ", " + vtx(v) + ") is traversed in the same direction "
                              "by faces " + fc(a) + " and " + fc(b) +
                              " (inconsistent orientation)",
                          "re-orient the faces consistently");
      }
      t.O_[h] = twin;
      if (twin != kNone) t.O_[twin] = h;
    }
  }  // the buckets are freed here, before the border pass (they are the build's peak)

  // Border loops -> virtual hole faces. Each border half-edge u->v contributes hole half-edge
  // v->u; the next border half-edge of the loop is the one ending at u.
  std::vector<uint32_t> border_ending_at(nv, kNone);
  for (uint32_t h = 0; h < nh; ++h) {
    if (t.O_[h] != kNone) continue;
    const uint32_t v = end_of(h);
    if (border_ending_at[v] != kNone)
      return face_error(Error::kNonManifoldVertex, input_of(h),
                        "vertex " + vtx(v) + " lies on the border twice (two holes or sheets "
                            "touch there, at face " + fc(input_of(h)) +
                            ")",
                        "split it into one vertex per fan");
    border_ending_at[v] = h;
  }
  std::vector<uint8_t> in_hole(nh, 0);
  // Hole half-edges are appended: one per border half-edge. Reserve so nothing is copied.
  size_t border = 0;
  for (uint32_t h = 0; h < nh; ++h) border += t.O_[h] == kNone;
  t.hole_E_.reserve(border);
  t.O_.reserve(nh + border);
  t.side_of_.reserve(t.side_of_.size() + border);
  for (uint32_t h = 0; h < nh; ++h) {
    if (t.O_[h] != kNone || in_hole[h]) continue;
    const uint32_t side = static_cast<uint32_t>(t.side_start_.size()) - 1;
    uint32_t b = h;
    do {
      in_hole[b] = 1;
      const uint32_t hh = t.half_edge_count();
      t.hole_E_.push_back(end_of(b));
      t.O_.push_back(b);
      t.O_[b] = hh;
      t.side_of_.push_back(side);
      b = border_ending_at[E[b]];
      // b == kNone cannot happen: at every vertex of an edge-manifold oriented surface the
      // border half-edges in and out are equally many.
    } while (b != h && b != kNone && !in_hole[b]);
    if (b != h)
      return face_error(Error::kNonManifoldVertex, input_of(h),
                        "the border through face " + fc(input_of(h)) + " does not close into a loop");
    t.side_start_.push_back(t.half_edge_count());
  }

  // One corner fan per vertex on the capped surface: the rotation x -> twin(prev(x)) around
  // each vertex must be a single cycle.
  const uint32_t nall = t.half_edge_count();
  if (!check_fans) return t;
  std::vector<uint8_t> seen(nall, 0);
  std::vector<uint8_t> fans(nv, 0);
  for (uint32_t h = 0; h < nall; ++h) {
    if (seen[h]) continue;
    uint32_t x = h;
    do {
      seen[x] = 1;
      x = t.O_[t.prev(HalfEdgeId(x)).v];
    } while (!seen[x]);
    const uint32_t v = t.start(HalfEdgeId(h)).v;
    if (++fans[v] > 1) {
      const uint32_t f = input_of(t.face(HalfEdgeId(h)).v >= t.nq_ + t.np_ ? t.O_[h] : h);
      return face_error(Error::kNonManifoldVertex, f,
                        "vertex " + vtx(v) + " is non-manifold: its faces form several fans "
                            "(e.g. two surfaces touch at this vertex, near face " + fc(f) +
                            ")",
                        "split it into one vertex per fan");
    }
  }
  return t;
}

// Components of the face adjacency graph (hole faces included), numbered by their smallest
// face id; returns per component its root face: the first hole face if it has a border,
// else its first quad (design/connectivity.md 6). The decoder learns the roots from the
// stream, so any deterministic rule works; this one is the reference's.
std::vector<uint32_t> conquest_roots(const EdgeTable& t) {
  const uint32_t nf = t.face_count();
  std::vector<uint32_t> parent(nf);
  for (uint32_t f = 0; f < nf; ++f) parent[f] = f;
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (uint32_t h = 0; h < t.half_edge_count(); ++h) {
    uint32_t a = find(t.face(HalfEdgeId(h)).v), b = find(t.face(t.twin(HalfEdgeId(h))).v);
    if (a != b) parent[a > b ? a : b] = a < b ? a : b;  // root = smallest face id
  }
  std::vector<uint32_t> comp_of_root(nf, kNoFace), roots;
  for (uint32_t f = 0; f < nf; ++f) {
    const uint32_t r = find(f);
    if (comp_of_root[r] == kNoFace) {  // r == f: f is the component's first (a quad)
      comp_of_root[r] = static_cast<uint32_t>(roots.size());
      roots.push_back(f);
    } else if (t.is_hole(FaceId(f)) && !t.is_hole(FaceId(roots[comp_of_root[r]]))) {
      roots[comp_of_root[r]] = f;  // first hole face of the component
    }
  }
  return roots;
}

}  // namespace quadzip::conn
