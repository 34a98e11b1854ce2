// The exact boundary of a partially decoded mesh, shared by the forward encoder and decoder
// (design/entropy.md section 5). Unlike the lazy Wrap&Zip decoder, every twin is known as soon
// as a face is attached, so the face count of every vertex ("degree so far") is exact, and
// that is the context which makes the opcodes cheap.
//
// Boundary half-edges form exact loops through explicit next/prev pointers, updated in O(k)
// per attached face: at each corner of the new face, the boundary edge arriving there is linked
// to the one leaving it (new edges of the face, or the neighbours of the edges it consumed).
// A vertex with more than one boundary out-edge is *pinched*; its out-edges are kept in a list
// (head per vertex, further links in a hash map) so that pins can be enumerated, newest first.
// Every step must match on both sides.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace quadzip::conn {

class ForwardState {
 public:
  static constexpr uint32_t kNone = 0xffffffffu;

  void reserve(size_t half_edges, size_t vertices, size_t faces) {
    for (auto* v : {&from_, &bnext_, &bprev_}) v->reserve(half_edges);
    paired_.reserve(half_edges);
    for (auto* v : {&vhead_, &bcount_, &degree_}) v->reserve(vertices);
    closed_.reserve(vertices);
    face_base_.reserve(faces + 1);
  }

  uint32_t vertex_count() const { return static_cast<uint32_t>(degree_.size()); }
  uint32_t half_edge_count() const { return static_cast<uint32_t>(from_.size()); }
  uint32_t face_count() const { return static_cast<uint32_t>(face_base_.size()); }
  uint64_t boundary_edges() const { return boundary_; }

  uint32_t from(uint32_t h) const { return from_[h]; }
  // For a boundary edge only (the coder asks for no other): where the next boundary edge starts.
  uint32_t to(uint32_t h) const { return from_[bnext_[h]]; }
  // Whether h has its twin: interior. Twins themselves are never needed again (the boundary
  // is what the coder reads), so one byte per half-edge instead of an index.
  bool paired(uint32_t h) const { return paired_[h] != 0; }
  uint32_t next_boundary(uint32_t h) const { return bnext_[h]; }
  uint32_t prev_boundary(uint32_t h) const { return bprev_[h]; }
  uint32_t degree(uint32_t v) const { return degree_[v]; }                 // faces so far
  uint32_t boundary_out(uint32_t v) const { return bcount_[v]; }           // > 1: pinched
  uint32_t first_out(uint32_t v) const { return vhead_[v]; }               // boundary out-edges
  uint32_t next_out(uint32_t h) const {
    if (pinch_next_.empty()) return kNone;
    const auto it = pinch_next_.find(h);
    return it == pinch_next_.end() ? kNone : it->second;
  }
  uint32_t face_base(uint32_t f) const { return face_base_[f]; }

  uint32_t add_vertex() {
    vhead_.push_back(kNone);
    bcount_.push_back(0);
    degree_.push_back(0);
    closed_.push_back(0);
    return static_cast<uint32_t>(degree_.size() - 1);
  }

  // A component's root: k new vertices W, all its edges on the boundary, one loop.
  uint32_t add_root(const uint32_t* w, uint32_t k) {
    const uint32_t b = push_face(w, k);
    for (uint32_t i = 0; i < k; ++i) {
      link(b + i, b + (i + 1 == k ? 0 : i + 1));
      add_out(b + i);
    }
    return b;
  }

  // True when the k vertices are distinct and existing (a forged stream may repeat one).
  bool distinct(const uint32_t* w, uint32_t k) {
    if (k <= 4) {  // quads and triangles: six comparisons, no table
      bool ok = true;
      for (uint32_t i = 0; i < k; ++i) {
        ok &= w[i] < vertex_count();
        for (uint32_t j = i + 1; j < k; ++j) ok &= w[i] != w[j];
      }
      return ok;
    }
    if (vmark_.size() < vertex_count()) vmark_.resize(vertex_count(), 0);  // only big faces need it
    ++stamp_;
    for (uint32_t i = 0; i < k; ++i) {
      if (w[i] >= vertex_count() || vmark_[w[i]] == stamp_) return false;
      vmark_[w[i]] = stamp_;
    }
    return true;
  }

  // Attaches face W[0..k-1] across boundary edge g (W0 = to(g), W1 = from(g)); tw[i] (i >= 1)
  // is the boundary edge twinned with the face's edge i, or kNone for a new boundary edge.
  // The caller has checked that every tw[i] is a distinct boundary edge other than g running
  // W[i+1] -> W[i]. Returns the face's first half-edge, or kNone if the boundary pointers are
  // inconsistent with the face, or if a vertex would close a second fan (possible only for
  // forged input; two_fans() tells which).
  uint32_t attach(uint32_t g, const uint32_t* w, const uint32_t* tw, uint32_t k) {
    auto consumed = [&](uint32_t i) { return i == 0 ? g : tw[i]; };
    const uint32_t b = push_face(w, k);
    // Twin the consumed (old boundary) edges first: an old edge with a twin is then exactly a
    // consumed one, since every other old edge in a boundary loop has none.
    for (uint32_t i = 0; i < k; ++i)
      if (i == 0 || tw[i] != kNone) paired_[consumed(i)] = 1, paired_[b + i] = 1;
    // Links are computed from the old pointers (read only from consumed edges, written only to
    // surviving ones, so the order does not matter).
    // Links to make, one per corner that does not close: on the stack for small faces.
    std::pair<uint32_t, uint32_t> small[8];
    std::pair<uint32_t, uint32_t>* links = small;
    if (k > 8) links_.resize(k), links = links_.data();
    uint32_t nlinks = 0;
    for (uint32_t j = 0; j < k; ++j) {
      const uint32_t pj = j == 0 ? k - 1 : j - 1;
      const bool pres = pj == 0 || tw[pj] != kNone, jres = j == 0 || tw[j] != kNone;
      const uint32_t left = pres ? bprev_[consumed(pj)] : b + pj;
      const uint32_t right = jres ? bnext_[consumed(j)] : b + j;
      const bool lc = left < b && paired_[left], rc = right < b && paired_[right];
      if (lc || rc) {
        // The corner closes a gap completely: the two consumed edges were neighbours, and the
        // fan of w[j] is complete. A vertex whose fan closes twice has two: not a manifold.
        if (pres && jres && left == consumed(j) && right == consumed(pj)) {
          if (closed_[w[j]]++ == 0) continue;
          two_fans_ = true;
        }
        return kNone;  // forged input; the caller stops decoding
      }
      links[nlinks++] = {left, right};
    }
    for (uint32_t i = 0; i < k; ++i)
      if (i == 0 || tw[i] != kNone) remove_out(consumed(i));
    for (uint32_t i = 1; i < k; ++i)
      if (tw[i] == kNone) add_out(b + i);
    for (uint32_t i = 0; i < nlinks; ++i) link(links[i].first, links[i].second);
    return b;
  }

  bool two_fans() const { return two_fans_; }

  // The decoder's output, moved out at the end: every half-edge's start vertex, in order, which
  // is the faces' corners (hole faces' ones removed by the caller).
  std::vector<uint32_t> take_from() { return std::move(from_); }

 private:
  uint32_t push_face(const uint32_t* w, uint32_t k) {
    const uint32_t b = half_edge_count();
    face_base_.push_back(b);
    from_.insert(from_.end(), w, w + k);
    bnext_.resize(b + k, kNone);
    bprev_.resize(b + k, kNone);
    paired_.resize(b + k, 0);
    for (uint32_t i = 0; i < k; ++i) ++degree_[w[i]];
    return b;
  }
  void link(uint32_t a, uint32_t b) { bnext_[a] = b, bprev_[b] = a; }
  // A vertex's boundary out-edges: a singly linked list, newest first. Lists hold one edge
  // except at pinched vertices, so removal by scanning is O(1) in practice.
  // The links beyond a list's head live in a hash map: only pinched vertices have them, so no
  // array per half-edge is needed (attach removes before it adds, so a vertex that swaps its
  // out-edge never holds two).
  void add_out(uint32_t h) {
    const uint32_t v = from_[h];
    if (vhead_[v] != kNone) pinch_next_[h] = vhead_[v];
    vhead_[v] = h;
    ++bcount_[v];
    ++boundary_;
  }
  // Unlinks h's successor link, returning it.
  uint32_t take_next(uint32_t h) {
    if (pinch_next_.empty()) return kNone;
    const auto it = pinch_next_.find(h);
    if (it == pinch_next_.end()) return kNone;
    const uint32_t n = it->second;
    pinch_next_.erase(it);
    return n;
  }
  void remove_out(uint32_t h) {
    const uint32_t v = from_[h];
    if (vhead_[v] == h) {
      vhead_[v] = take_next(h);
    } else {
      // h is further down the list: it was on the boundary. Find its predecessor.
      uint32_t x = vhead_[v];
      while (true) {
        if (x == kNone) return;
        const auto it = pinch_next_.find(x);
        if (it == pinch_next_.end()) return;
        if (it->second == h) {
          const uint32_t n = take_next(h);
          if (n == kNone) pinch_next_.erase(it);
          else it->second = n;
          break;
        }
        x = it->second;
      }
    }
    --bcount_[v];
    --boundary_;
  }

  std::vector<uint32_t> from_, bnext_, bprev_;
  std::unordered_map<uint32_t, uint32_t> pinch_next_;  // boundary out-edge -> the next at its vertex
  std::vector<uint8_t> paired_;
  std::vector<uint32_t> vhead_, bcount_, degree_, vmark_;
  std::vector<uint32_t> face_base_;
  std::vector<uint8_t> closed_;  // per vertex: its fan was closed (at most once)
  bool two_fans_ = false;
  std::vector<std::pair<uint32_t, uint32_t>> links_;
  uint32_t stamp_ = 0;
  uint64_t boundary_ = 0;
};

}  // namespace quadzip::conn
