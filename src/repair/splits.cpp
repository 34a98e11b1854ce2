#include "repair/splits.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <unordered_map>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"

namespace quadzip::repair {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

struct Models {
  entropy::AdaptiveBit same[3], fresh[3];  // [min(copies so far, 3) - 1]
};

// Walks the corners in decoder order (FORMAT.md 15). corners: decoded vertex ids, rewritten to
// final ids; source gets each new copy's vertex. Encoding: input_of(corner) is the corner's
// input vertex (each input vertex one final vertex). Returns false on a value no encoder writes.
template <class Io, class InputOf>
bool code_splits(Io& io, uint32_t vertices, std::vector<uint32_t>& corners, std::vector<uint32_t>& source,
                 uint64_t declared, InputOf&& input_of) {
  Models m;
  std::vector<uint32_t> last(vertices, kNone);
  std::unordered_map<uint32_t, std::vector<uint32_t>> extra;  // vertex -> its copies after itself
  std::unordered_map<uint32_t, uint32_t> final_of_input;       // encoding only
  for (size_t c = 0; c < corners.size(); ++c) {
    const uint32_t d = corners[c];
    if (d >= vertices) return false;
    uint32_t want = 0;
    if constexpr (Io::kEncoding) {
      const uint32_t u = input_of(c);
      auto [it, fresh] = final_of_input.try_emplace(u, 0);
      if (fresh) it->second = last[d] == kNone ? d : vertices + uint32_t(source.size());
      want = it->second;
    }
    if (last[d] == kNone) {  // the vertex's first corner keeps it
      last[d] = d;
      continue;
    }
    auto found = extra.find(d);
    const size_t count = 1 + (found == extra.end() ? 0 : found->second.size());
    const int ctx = int(std::min<size_t>(count, 3)) - 1;
    uint32_t got;
    if (io.bit(m.same[ctx], want == last[d])) {
      got = last[d];
    } else if (io.bit(m.fresh[ctx], want == vertices + source.size())) {
      if (source.size() >= declared) return false;
      got = vertices + uint32_t(source.size());
      source.push_back(d);
      extra[d].push_back(got);
    } else {
      if (count < 2) return false;  // the one copy is the last one
      const std::vector<uint32_t>& more = found->second;
      uint32_t at = 0;
      if constexpr (Io::kEncoding) at = want == d ? 0 : uint32_t(1 + (std::find(more.begin(), more.end(), want) - more.begin()));
      at = io.uniform(uint32_t(count), at);
      if (at >= count) return false;
      got = at == 0 ? d : more[at - 1];
    }
    last[d] = got;
    corners[c] = got;
  }
  return source.size() == declared;
}

}  // namespace

std::optional<Welded> weld(const Mesh& input) {
  const size_t nv = input.vertex_count();
  std::vector<uint8_t> referenced(nv, 0);
  for (uint32_t v : input.face_indices)
    if (v < nv) referenced[v] = 1;
  const size_t used = size_t(std::count(referenced.begin(), referenced.end(), uint8_t{1}));
  // The first vertex at each position, in a flat open-addressed table of vertex ids keyed by
  // the position's bits (this runs on every mesh before any thread starts: a node-based map
  // took a quarter of a 1M-quad compress).
  const auto bits = [&](size_t v, int c) {
    uint32_t b;
    std::memcpy(&b, &input.positions[3 * v + size_t(c)], sizeof b);
    return b;
  };
  const auto hash = [&](size_t v) {
    uint64_t h = (uint64_t{bits(v, 0)} << 32 | bits(v, 1)) * 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 29) ^ bits(v, 2)) * 0xBF58476D1CE4E5B9ull;
    return h ^ (h >> 32);
  };
  const size_t capacity = std::bit_ceil(std::max<size_t>(16, 2 * used));
  constexpr uint32_t kEmpty = 0xffffffffu;
  std::vector<uint32_t> slot(capacity, kEmpty);
  // The slot of v's position: the first vertex there, or kEmpty (then v is put there).
  const auto first_at = [&](size_t v) -> uint32_t& {
    size_t at = hash(v) & (capacity - 1);
    for (; slot[at] != kEmpty; at = (at + 1) & (capacity - 1))
      if (bits(slot[at], 0) == bits(v, 0) && bits(slot[at], 1) == bits(v, 1) && bits(slot[at], 2) == bits(v, 2)) break;
    return slot[at];
  };
  // Counted first, the ids after, for a mesh that welds: most do not, and their ids cost as
  // much again (a 4 MB array at 1M vertices, written at random).
  size_t repeats = 0;
  for (size_t v = 0; v < nv; ++v)
    if (referenced[v]) {
      uint32_t& first = first_at(v);
      if (first == kEmpty) first = uint32_t(v);
      else ++repeats;
    }
  if (100 * repeats < used) return std::nullopt;
  Welded w;
  w.welded_of.assign(nv, 0);
  uint32_t next = 0;
  for (size_t v = 0; v < nv; ++v) {
    const uint32_t first = referenced[v] ? first_at(v) : uint32_t(v);  // an isolated vertex keeps its own
    w.welded_of[v] = first == v ? next++ : w.welded_of[first];
  }
  std::vector<uint32_t>().swap(slot);
  // Fresh ids were given in increasing order: a vertex is the first at its position iff its id
  // is the next one.
  w.mesh.positions.reserve(3 * size_t{next});
  for (size_t v = 0, expect = 0; v < nv; ++v)
    if (w.welded_of[v] == expect) {
      w.mesh.positions.insert(w.mesh.positions.end(), input.positions.begin() + 3 * long(v),
                              input.positions.begin() + 3 * long(v) + 3);
      ++expect;
    }
  w.mesh.face_offsets = input.face_offsets;
  w.mesh.face_indices.reserve(input.face_indices.size());
  for (uint32_t v : input.face_indices) w.mesh.face_indices.push_back(v < nv ? w.welded_of[v] : v);
  return w;
}

std::vector<uint8_t> write_splits(const Mesh& input, const Welded& welded, const conn::ConquestOrder& order,
                                  std::vector<uint32_t>& final_order) {
  const uint32_t nv = uint32_t(order.vertex_order.size());
  std::vector<uint32_t> rank(nv);
  for (uint32_t i = 0; i < nv; ++i) rank[order.vertex_order[i]] = i;
  // The decoded corners and, per corner, its input vertex.
  std::vector<uint32_t> corners, inputs;
  corners.reserve(input.face_indices.size()), inputs.reserve(input.face_indices.size());
  for (auto [f, rot] : order.face_order) {
    const auto c = input.face(f);
    for (size_t j = 0; j < c.size(); ++j) {
      const uint32_t u = c[(rot + j) % c.size()];
      inputs.push_back(u);
      corners.push_back(rank[welded.welded_of[u]]);
    }
  }
  // First the copies' count: a dry run.
  std::vector<uint32_t> source;
  {
    std::vector<uint32_t> scratch = corners;
    entropy::EncodeIo dry;
    code_splits(dry, nv, scratch, source, UINT64_MAX, [&](size_t c) { return inputs[c]; });
  }
  const uint64_t copies = source.size();
  source.clear();
  std::vector<uint32_t> finals = corners;
  entropy::EncodeIo io;
  code_splits(io, nv, finals, source, copies, [&](size_t c) { return inputs[c]; });
  // A final vertex is its corners' input vertex; an unreferenced welded vertex is an
  // unreferenced input vertex, one each.
  final_order.assign(nv + copies, 0);
  for (size_t c = 0; c < finals.size(); ++c) final_order[finals[c]] = inputs[c];
  std::vector<uint32_t> input_of_welded(welded.mesh.vertex_count(), 0);
  for (uint32_t u = 0; u < welded.welded_of.size(); ++u) input_of_welded[welded.welded_of[u]] = u;
  std::vector<uint8_t> seen(nv + copies, 0);
  for (uint32_t f : finals) seen[f] = 1;
  for (uint32_t d = 0; d < nv; ++d)
    if (!seen[d]) final_order[d] = input_of_welded[order.vertex_order[d]];
  core::ByteWriter out;
  out.varint(copies);
  out.bytes(io.rc.finish());
  return std::move(out.buffer());
}

std::optional<Status> apply_splits(std::span<const uint8_t> section, Mesh& mesh, uint64_t* copies) {
  core::ByteReader in(section);
  const uint64_t declared = in.varint();
  if (!in.ok()) return make_error(Error::kTruncated, "split section truncated");
  // Each copy takes at least one corner of its own.
  if (declared > mesh.face_indices.size()) return make_error(Error::kCorrupt, "split section: more copies than corners");
  entropy::DecodeIo io(in.bytes(in.remaining()));
  std::vector<uint32_t> source;
  const uint32_t nv = uint32_t(mesh.vertex_count());
  const bool ok = code_splits(io, nv, mesh.face_indices, source, declared, [](size_t) { return 0u; });
  if (io.ran_out()) return make_error(Error::kTruncated, "split section ends early");
  if (!ok) return make_error(Error::kCorrupt, "split section: bad copy");
  mesh.positions.reserve(mesh.positions.size() + 3 * source.size());
  for (uint32_t d : source)
    for (int k = 0; k < 3; ++k) mesh.positions.push_back(mesh.positions[3 * size_t{d} + k]);
  if (copies) *copies = source.size();
  return std::nullopt;
}

}  // namespace quadzip::repair
