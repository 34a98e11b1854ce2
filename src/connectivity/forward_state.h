// The exact boundary of a partially decoded mesh, shared by the forward encoder and decoder
// (design/entropy.md section 5). Unlike the lazy Wrap&Zip decoder, every twin is known as soon
// as a face is attached, so the face count of every vertex ("degree so far") is exact, and
// that is the context which makes the opcodes cheap.
//
// Boundary half-edges form exact loops through explicit next/prev pointers, updated in O(k)
// per attached face: at each corner of the new face, the boundary edge arriving there is linked
// to the one leaving it (new edges of the face, or the neighbours of the edges it consumed).
// A vertex with more than one boundary out-edge is *pinched*; its out-edges are kept in a list
// (head per vertex, each edge linking the next) so that pins can be enumerated, newest first.
// Every step must match on both sides.
//
// Memory: the conquest keeps the boundary short (a few thousand edges on a million quads), so
// the links live in a pool of boundary slots, reused as edges pair up, and each half-edge
// holds only its start vertex (which becomes the decoded corner) and its slot: 8 bytes per
// half-edge instead of 13, and 6 per vertex (list head, degree so far, fan closed).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace quadzip::conn {

class ForwardState {
 public:
  static constexpr uint32_t kNone = 0xffffffffu;

  void reserve(size_t half_edges, size_t vertices) {
    from_.reserve(half_edges), slot_.reserve(half_edges);
    vhead_.reserve(vertices), fan_.reserve(vertices);
  }
  // Where growth beyond the reservation stops doubling: the counts the header declares. The
  // decoder's first reservation is capped (a forged header may inflate the counts), so a mesh
  // that codes very few bytes per face grows; doubling past the true size would leave up to
  // twice the memory reserved, so the last step goes to the declared size instead (each step
  // is still at most twice what was really decoded).
  void grow_up_to(size_t half_edges, size_t vertices) { half_edge_limit_ = half_edges, vertex_limit_ = vertices; }
  // Keep every half-edge's twin (kNone while on the boundary): the decoder's, for a triangle
  // mesh's traversal order (geometry/traversal.h), which would otherwise rebuild them.
  void keep_twins() {  // after reserve(): the twins grow with the half-edges, never by copying
    keep_twins_ = true;
    twin_.reserve(from_.capacity());
  }
  std::vector<uint32_t> take_twins() {
    twin_.resize(half_edges_);
    return std::move(twin_);
  }

  uint32_t vertex_count() const { return static_cast<uint32_t>(fan_.size()); }
  uint32_t half_edge_count() const { return half_edges_; }
  uint64_t boundary_edges() const { return boundary_; }

  uint32_t from(uint32_t h) const { return from_[h]; }
  // For a boundary edge only (the coder asks for no other): where the next boundary edge starts.
  uint32_t to(uint32_t h) const { return from_[next_boundary(h)]; }
  // Whether h has its twin: interior. Twins themselves are never needed again (the boundary
  // is what the coder reads), so a paired edge just gives its slot back.
  bool paired(uint32_t h) const { return slot_[h] == kPairedSlot; }
  // Boundary links. Asked of a paired edge (which a consistent coder never does) they read the
  // sentinel slot, which points at half-edge 0: wrong but in range, and refused later.
  uint32_t next_boundary(uint32_t h) const { return pool_[slot_[h]].next; }
  uint32_t prev_boundary(uint32_t h) const { return pool_[slot_[h]].prev; }
  uint32_t degree(uint32_t v) const { return fan_[v] & kDegreeMask; }  // faces so far, saturating at 127
  bool on_boundary(uint32_t v) const { return vhead_[v] != kNone; }
  bool pinched(uint32_t v) const {  // more than one boundary out-edge
    return vhead_[v] != kNone && next_out(vhead_[v]) != kNone;
  }
  uint32_t boundary_out(uint32_t v) const {  // walks the list: for pinched vertices
    uint32_t n = 0;
    for (uint32_t e = vhead_[v]; e != kNone; e = next_out(e)) ++n;
    return n;
  }
  uint32_t first_out(uint32_t v) const { return vhead_[v]; }  // boundary out-edges, newest first
  uint32_t next_out(uint32_t h) const { return pool_[slot_[h]].next_out; }

  uint32_t add_vertex() {
    if (fan_.size() == fan_.capacity()) {
      const size_t n = next_capacity(fan_.size(), 1, vertex_limit_);
      vhead_.reserve(n), fan_.reserve(n);
    }
    vhead_.push_back(kNone);
    fan_.push_back(0);
    return static_cast<uint32_t>(fan_.size() - 1);
  }

  // A component's root: k new vertices W, all its edges on the boundary, one loop.
  uint32_t add_root(const uint32_t* w, uint32_t k) {
    const uint32_t b = push_face(w, k);
    for (uint32_t i = 0; i < k; ++i) slot_[b + i] = take_slot();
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
  // forged input; two_fans() tells which). After a failure the state is not to be used again.
  uint32_t attach(uint32_t g, const uint32_t* w, const uint32_t* tw, uint32_t k) {
    // Quads, nearly every face, get loops of a fixed length the compiler unrolls (a third
    // fewer instructions per attach than the loops over k).
    return k == 4 ? attach_k<4>(g, w, tw, 4) : attach_k<0>(g, w, tw, k);
  }

  bool two_fans() const { return two_fans_; }

  // The decoder's output, moved out at the end: every half-edge's start vertex, in order, which
  // is the faces' corners (hole faces' ones removed by the caller).
  std::vector<uint32_t> take_from() {
    from_.resize(half_edges_);
    return std::move(from_);
  }

 private:
  // attach() for faces of degree K, or of any degree k if K is 0.
  template <uint32_t K>
  uint32_t attach_k(uint32_t g, const uint32_t* w, const uint32_t* tw, uint32_t k_any) {
    const uint32_t k = K ? K : k_any;
    auto consumed = [&](uint32_t i) { return i == 0 ? g : tw[i]; };
    auto is_consumed = [&](uint32_t i) { return i == 0 || tw[i] != kNone; };
    // Per corner: the consumed edges' slots (their links are read after they are paired).
    uint32_t small[8];
    uint32_t* cslot = small;
    if (!K && k > 8) cslots_.resize(k), cslot = cslots_.data();
    for (uint32_t i = 0; i < k; ++i) {
      if (!is_consumed(i)) continue;
      remove_out(consumed(i));  // while its list neighbours still have their slots
      cslot[i] = slot_[consumed(i)];
      slot_[consumed(i)] = kPairedSlot;
    }
    const uint32_t b = push_face<K>(w, k);  // its edges start paired; new boundary ones get slots
    if (keep_twins_) [[unlikely]]
      for (uint32_t i = 0; i < k; ++i)
        if (is_consumed(i)) twin_[b + i] = consumed(i), twin_[consumed(i)] = b + i;
    // Links are computed from the old pointers (read only from consumed edges, written only to
    // surviving ones, so the order does not matter). An old edge that is paired now is exactly
    // a consumed one, since every other old edge in a boundary loop has no twin.
    // Links to make, one per corner that does not close: on the stack for small faces.
    std::pair<uint32_t, uint32_t> small_links[8];
    std::pair<uint32_t, uint32_t>* links = small_links;
    if (!K && k > 8) links_.resize(k), links = links_.data();
    uint32_t nlinks = 0;
    for (uint32_t j = 0; j < k; ++j) {
      const uint32_t pj = j == 0 ? k - 1 : j - 1;
      const bool pres = is_consumed(pj), jres = is_consumed(j);
      const uint32_t left = pres ? pool_[cslot[pj]].prev : b + pj;
      const uint32_t right = jres ? pool_[cslot[j]].next : b + j;
      const bool lc = left < b && paired(left), rc = right < b && paired(right);
      if (lc || rc) {
        // The corner closes a gap completely: the two consumed edges were neighbours, and the
        // fan of w[j] is complete. A vertex whose fan closes twice has two: not a manifold.
        if (pres && jres && left == consumed(j) && right == consumed(pj)) {
          if (!(fan_[w[j]] & kClosed)) {
            fan_[w[j]] |= kClosed;
            continue;
          }
          two_fans_ = true;
        }
        return kNone;  // forged input; the caller stops decoding
      }
      links[nlinks++] = {left, right};
    }
    for (uint32_t i = 0; i < k; ++i)
      if (is_consumed(i)) give_slot(cslot[i]);
    for (uint32_t i = 1; i < k; ++i)
      if (!is_consumed(i)) slot_[b + i] = take_slot(), add_out(b + i);
    for (uint32_t i = 0; i < nlinks; ++i) link(links[i].first, links[i].second);
    return b;
  }

  // Slot 0 is the sentinel of paired edges; free slots are chained through `next`.
  static constexpr uint32_t kPairedSlot = 0;
  struct Slot {
    uint32_t next = 0, prev = 0;  // boundary loop neighbours (half-edges)
    uint32_t next_out = kNone;    // the next boundary out-edge at the same vertex
  };

  uint32_t take_slot() {
    if (free_slot_ != kNone) {
      const uint32_t s = free_slot_;
      free_slot_ = pool_[s].next;
      pool_[s] = Slot{};
      return s;
    }
    pool_.push_back(Slot{});
    return static_cast<uint32_t>(pool_.size() - 1);
  }
  void give_slot(uint32_t s) {
    pool_[s].next = free_slot_;
    free_slot_ = s;
  }
  static size_t next_capacity(size_t size, size_t more, size_t limit) {
    const size_t need = size + more, doubled = std::max(2 * size, need);
    return need > limit ? doubled : std::min(doubled, limit);
  }
  // The arrays' sizes run ahead of the half-edges in use (half_edges_) in steps of kAhead:
  // growing a std::vector per face (insert, resize) was a call per face that no compiler
  // inlines; a step zeroes a few KB just before they are written anyway.
  static constexpr size_t kAhead = 4096;
  template <uint32_t K = 0>
  uint32_t push_face(const uint32_t* w, uint32_t k_any) {
    const uint32_t k = K ? K : k_any;
    const uint32_t b = half_edges_;
    if (b + size_t{k} > from_.size()) [[unlikely]] {
      if (b + size_t{k} > from_.capacity()) {
        const size_t n = next_capacity(b, k, half_edge_limit_);
        from_.reserve(n), slot_.reserve(n);
        if (keep_twins_) twin_.reserve(n);
      }
      const size_t n = std::min(from_.capacity(), std::max(b + size_t{k}, from_.size() + kAhead));
      from_.resize(n), slot_.resize(n);
      if (keep_twins_) twin_.resize(n);  // all written: a decoded mesh pairs every half-edge
    }
    uint32_t* from = from_.data() + b;
    uint32_t* slot = slot_.data() + b;
    for (uint32_t i = 0; i < k; ++i) {
      from[i] = w[i], slot[i] = kPairedSlot;
      fan_[w[i]] += (fan_[w[i]] & kDegreeMask) != kDegreeMask;
    }
    half_edges_ = b + k;
    return b;
  }
  void link(uint32_t a, uint32_t b) { pool_[slot_[a]].next = b, pool_[slot_[b]].prev = a; }
  // A vertex's boundary out-edges: a singly linked list, newest first. Lists hold one edge
  // except at pinched vertices, so removal by scanning is O(1) in practice (attach removes
  // before it adds, so a vertex that swaps its out-edge never holds two).
  void add_out(uint32_t h) {
    const uint32_t v = from_[h];
    pool_[slot_[h]].next_out = vhead_[v];
    vhead_[v] = h;
    ++boundary_;
  }
  void remove_out(uint32_t h) {
    const uint32_t v = from_[h];
    const uint32_t after = pool_[slot_[h]].next_out;
    if (vhead_[v] == h) {
      vhead_[v] = after;
    } else {
      // h is further down the list: find its predecessor.
      uint32_t x = vhead_[v];
      while (x != kNone && pool_[slot_[x]].next_out != h) x = pool_[slot_[x]].next_out;
      if (x == kNone) return;  // not listed (cannot happen for a boundary edge)
      pool_[slot_[x]].next_out = after;
    }
    --boundary_;
  }

  std::vector<uint32_t> from_, slot_;  // per half-edge (sized ahead: half_edges_ in use)
  std::vector<uint32_t> twin_;         // per half-edge, if kept (sized as from_)
  bool keep_twins_ = false;
  uint32_t half_edges_ = 0;
  std::vector<Slot> pool_{Slot{}};     // [0]: the paired sentinel
  uint32_t free_slot_ = kNone;
  std::vector<uint32_t> vhead_, vmark_;  // per vertex: first boundary out-edge; big-face marks
  // Per vertex: faces so far (low 7 bits, saturating; the coder reads at most 7) and whether
  // its fan has closed (the top bit; at most once).
  static constexpr uint8_t kDegreeMask = 0x7f, kClosed = 0x80;
  std::vector<uint8_t> fan_;
  bool two_fans_ = false;
  std::vector<std::pair<uint32_t, uint32_t>> links_;
  std::vector<uint32_t> cslots_;
  uint32_t stamp_ = 0;
  uint64_t boundary_ = 0;
  size_t half_edge_limit_ = 0, vertex_limit_ = 0;
};

}  // namespace quadzip::conn
