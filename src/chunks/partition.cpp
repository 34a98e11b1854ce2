#include "chunks/partition.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <memory>
#include <utility>

#include "core/parallel.h"
#include "core/poles.h"

namespace quadzip::chunks {
namespace {

constexpr uint32_t kNone = RegionGrower::kNone;

// Per corner i of face f (the edge from corner i to the next): the face across that edge, or
// kNone. Edges are bucketed by their smaller vertex, so both sides of an edge meet in one short
// bucket: a sort and a scan, not a probe into another vertex's list per edge. The sort is in two
// steps so that no write lands at random in a large array (on a mesh stored in random order,
// each such write is a cache miss; one step, filing every side straight under its vertex, took
// 46 ms of 93 at 1M quads and did not get faster on two threads): the sides go first to coarse
// buckets of 2^shift vertices (a thousand write streams, each at its own cache line), then each
// coarse bucket, small enough for the cache, is sorted by vertex and paired. Threads take
// ranges of faces in the first step (at offsets from per-thread counts, so the order within a
// bucket, and so the pairing of an edge with more than two sides, does not depend on the
// thread count: faces in order) and coarse buckets in the second.
std::unique_ptr<uint32_t[]> edge_neighbours(const Mesh& m, unsigned threads) {
  const size_t nv = m.vertex_count(), nc = m.face_indices.size();
  const uint32_t nf = uint32_t(m.face_count());
  // 12 bytes a side (16 with the smaller vertex and the corner whole: 16 MB more at 1M quads,
  // whose fresh pages cost more than the reads of face_offsets that find the corner).
  struct Side {
    uint32_t other, face;  // other: the edge's larger vertex
    uint32_t packed;       // the smaller vertex's bits below `shift`, then the corner's place in the face
  };
  uint32_t widest = 1;  // the most corners of a face
  for (uint32_t f = 0; f < nf; ++f) widest = std::max(widest, m.face_offsets[f + 1] - m.face_offsets[f]);
  const unsigned place_bits = unsigned(std::bit_width(widest - 1));
  const unsigned shift = unsigned(std::clamp(int(std::bit_width(nv)) - 10, 0, 32 - int(place_bits)));
  const size_t coarse = (nv >> shift) + 1;
  const uint32_t mask = shift ? (1u << shift) - 1 : 0;
  const unsigned t_count = std::max(1u, std::min({core::thread_count(threads), nf / 65536 + 1, 16u}));
  auto face_range = [&](unsigned t) { return std::pair<uint32_t, uint32_t>(uint32_t(uint64_t{nf} * t / t_count), uint32_t(uint64_t{nf} * (t + 1) / t_count)); };
  auto run = [&](auto&& fn) { core::parallel_for(t_count, t_count, [&](size_t t) { fn(unsigned(t)); }); };
  // count[t][b]: sides thread t files under coarse bucket b; then where its next one goes.
  std::vector<std::vector<uint32_t>> count(t_count, std::vector<uint32_t>(coarse, 0));
  run([&](unsigned t) {
    auto [f0, f1] = face_range(t);
    for (uint32_t f = f0; f < f1; ++f) {
      const auto c = m.face(f);
      for (size_t i = 0; i < c.size(); ++i) ++count[t][std::min(c[i], c[(i + 1) % c.size()]) >> shift];
    }
  });
  std::vector<uint32_t> start(coarse + 1, 0);
  for (uint32_t b = 0, at = 0; b < coarse; ++b) {
    start[b] = at;
    for (unsigned t = 0; t < t_count; ++t) {
      const uint32_t n = count[t][b];
      count[t][b] = at;
      at += n;
    }
    start[b + 1] = at;
  }
  // Not zeroed: the fill writes every slot, on the threads.
  std::unique_ptr<Side[]> sides(new Side[nc]);
  run([&](unsigned t) {
    auto [f0, f1] = face_range(t);
    std::vector<uint32_t>& at = count[t];
    for (uint32_t f = f0; f < f1; ++f) {
      const auto c = m.face(f);
      for (size_t i = 0; i < c.size(); ++i) {
        const uint32_t a = c[i], b = c[(i + 1) % c.size()], low = std::min(a, b);
        sides[at[low >> shift]++] = {std::max(a, b), f, (low & mask) | uint32_t(i) << shift};
      }
    }
  });
  // Every corner is one side, so every entry of `across` is written once, here: no fill first,
  // and a paired side is marked (other = kNone, which no vertex is), not looked up in `across`.
  std::unique_ptr<uint32_t[]> across(new uint32_t[nc]);
  std::atomic<size_t> next_bucket{0};
  run([&](unsigned) {
    std::vector<Side> sorted;
    std::vector<uint32_t> fine((size_t{1} << shift) + 1);  // per vertex of the bucket, and one more
    const auto by_other = [](const Side& x, const Side& y) { return x.other < y.other; };
    for (size_t cb; (cb = next_bucket.fetch_add(1, std::memory_order_relaxed)) < coarse;) {
      const Side* in = sides.get() + start[cb];
      const uint32_t n = start[cb + 1] - start[cb];
      // By vertex, stably (faces in order within a vertex).
      std::fill(fine.begin(), fine.end(), 0);
      for (uint32_t i = 0; i < n; ++i) ++fine[(in[i].packed & mask) + 1];
      for (size_t v = 1; v < fine.size(); ++v) fine[v] += fine[v - 1];
      sorted.resize(n);
      for (uint32_t i = 0; i < n; ++i) sorted[fine[in[i].packed & mask]++] = in[i];
      const auto corner = [&](const Side& x) { return m.face_offsets[x.face] + (uint64_t{x.packed} >> shift); };
      // fine[v] is now where vertex v's sides end.
      for (uint32_t v = 0, b0 = 0; v <= mask && b0 < n; b0 = fine[v++]) {
        const uint32_t b1 = fine[v];
        // A pole's bucket is sorted by the other vertex, stably (the same pairs; unsorted, a fan
        // of 200,000 triangles took 5 s), so that an edge's sides end where its other vertex does.
        const bool by_pole = b1 - b0 > core::kPoleEntries;
        if (by_pole) std::stable_sort(sorted.begin() + b0, sorted.begin() + b1, by_other);
        for (uint32_t i = b0; i < b1; ++i) {
          Side& a = sorted[i];
          if (a.other == kNone) continue;  // paired with an earlier side
          uint32_t face = kNone;
          for (uint32_t j = i + 1; j < b1; ++j) {
            Side& b = sorted[j];
            if (b.other == a.other && b.face != a.face) {
              across[corner(b)] = a.face, face = b.face, b.other = kNone;
              break;
            }
            if (by_pole && b.other > a.other && b.other != kNone) break;
          }
          across[corner(a)] = face;
        }
      }
    }
  });
  return across;
}

}  // namespace

RegionGrower::RegionGrower(const Mesh& mesh, uint32_t part_faces, unsigned threads)
    : mesh_(mesh), part_faces_(std::max(1u, part_faces)) {
  const uint32_t nv = uint32_t(mesh.vertex_count());
  for (uint32_t v : mesh.face_indices)
    if (v >= nv) {
      ok_ = false;
      return;
    }
  across_ = edge_neighbours(mesh, threads);
  state_.resize(mesh.face_count());
  faces_.reserve(mesh.face_count());  // never reallocated: faces() stays valid
  start_.reserve(mesh.face_count() / part_faces_ + 3);
  owner_.assign(nv, kNone);
}

uint32_t RegionGrower::next_seed() {
  const uint32_t nf = uint32_t(state_.size());
  auto free_neighbour = [&](uint32_t f) {
    for (uint32_t i = mesh_.face_offsets[f]; i < mesh_.face_offsets[f + 1]; ++i)
      if (across_[i] != kNone && state_[across_[i]].region == kNone) return across_[i];
    return kNone;
  };
  // The first free neighbour of the oldest face of the regions so far: regions grow side by side.
  for (; frontier_at_ < faces_.size(); ++frontier_at_)
    if (const uint32_t g = free_neighbour(faces_[frontier_at_]); g != kNone) return g;
  while (lowest_ < nf && state_[lowest_].region != kNone) ++lowest_;
  return lowest_;
}

bool RegionGrower::grow() {
  const uint32_t nf = uint32_t(state_.size());
  if (finished_ || !ok_) return false;
  const uint32_t id = count();
  uint32_t size = 0;
  size_t bucket_at[4] = {0, 0, 0, 0};
  auto take = [&](uint32_t f) {
    state_[f].region = id, faces_.push_back(f), ++size, ++assigned_;
    for (uint32_t v : mesh_.face(f))
      if (owner_[v] == kNone) owner_[v] = id;
    for (uint32_t i = mesh_.face_offsets[f]; i < mesh_.face_offsets[f + 1]; ++i) {
      const uint32_t g = across_[i];
      if (g == kNone || state_[g].region != kNone) continue;
      FaceState& s = state_[g];
      if (s.touching == 0) {
        touched_.push_back(g);
        // On a mesh stored in random order each face read here is a cache miss, and one
        // face's corners lead to the next: fetched ahead (the regions grew 30 % faster).
        __builtin_prefetch(&mesh_.face_offsets[g]);
      }
      if (s.touching < 255) ++s.touching;
      bucket_[std::min<uint32_t>(s.touching, 4) - 1].push_back(g);
    }
  };
  while (size < part_faces_ && assigned_ < nf) {
    uint32_t f = kNone;
    for (int b = 3; b >= 0 && f == kNone; --b)
      while (bucket_at[b] < bucket_[b].size()) {
        const uint32_t g = bucket_[b][bucket_at[b]++];
        if (state_[g].region == kNone && std::min<uint32_t>(state_[g].touching, 4) - 1 == uint32_t(b)) {
          f = g;
          // The next candidate is likely taken next: its corners and neighbours on the way.
          if (bucket_at[b] < bucket_[b].size()) {
            const uint32_t at = mesh_.face_offsets[bucket_[b][bucket_at[b]]];
            __builtin_prefetch(&mesh_.face_indices[at]);
            __builtin_prefetch(&across_[at]);
          }
          break;
        }
      }
    if (f == kNone) f = next_seed();  // this piece of the region is done: another seed
    take(f);
  }
  for (uint32_t g : touched_) state_[g].touching = 0;
  touched_.clear();
  for (auto& b : bucket_) b.clear();
  start_.push_back(uint32_t(faces_.size()));
  if (assigned_ == nf) {
    for (uint32_t v = 0; v < owner_.size(); ++v)
      if (owner_[v] == kNone) isolated_.push_back(v);
    finished_ = true;
  }
  return true;
}

}  // namespace quadzip::chunks
