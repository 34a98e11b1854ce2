#include "attributes/corner_attributes.h"

#include <algorithm>
#include <memory>
#include <string>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "geometry/float_grid.h"
#include "geometry/residual_coder.h"

namespace quadzip::attr {

namespace {

using entropy::AdaptiveBit;
using entropy::DecodeIo;
using entropy::EncodeIo;

constexpr uint8_t kTexcoords = 1, kNormals = 2, kPartial = 1;
constexpr uint64_t kMaxEntries = uint64_t{1} << 28;

struct Models {
  AdaptiveBit has, seen[4], first[4], fresh[2];
};

// Per vertex, the entries used at it so far, in order of first use there.
struct VertexLists {
  std::vector<uint32_t> head, tail, count;
  std::vector<uint32_t> entry, next;
  explicit VertexLists(size_t vertices) : head(vertices, kNoAttribute), tail(vertices, kNoAttribute), count(vertices, 0) {}
  // Position of x in v's list, or kNoAttribute.
  uint32_t find(uint32_t v, uint32_t x) const {
    uint32_t r = 0;
    for (uint32_t k = head[v]; k != kNoAttribute; k = next[k], ++r)
      if (entry[k] == x) return r;
    return kNoAttribute;
  }
  uint32_t at(uint32_t v, uint32_t r) const {
    uint32_t k = head[v];
    while (r-- > 0) k = next[k];
    return entry[k];
  }
  void add(uint32_t v, uint32_t x) {
    const uint32_t k = uint32_t(entry.size());
    entry.push_back(x), next.push_back(kNoAttribute);
    if (tail[v] == kNoAttribute) head[v] = k; else next[tail[v]] = k;
    tail[v] = k;
    ++count[v];
  }
};

// The entry of every corner (ids in order of first use) given each corner's vertex.
template <class Io>
bool code_entries(Io& io, std::span<const uint32_t> corner_vertex, std::vector<uint32_t>& ids, uint64_t table,
                  bool partial, size_t vertices) {
  Models m;
  VertexLists lists(vertices);
  uint64_t used = 0;
  if constexpr (!Io::kEncoding) ids.assign(corner_vertex.size(), kNoAttribute);
  for (size_t c = 0; c < corner_vertex.size(); ++c) {
    if constexpr (!Io::kEncoding)
      if ((c & 1023) == 0 && io.rc.overrun() > 8) return false;
    const uint32_t v = corner_vertex[c];
    uint32_t x = Io::kEncoding ? ids[c] : 0;
    if (partial && !io.bit(m.has, x != kNoAttribute)) {
      ids[c] = kNoAttribute;
      continue;
    }
    const uint32_t n = lists.count[v];
    const uint32_t r = Io::kEncoding ? lists.find(v, x) : 0;
    if (n > 0 && io.bit(m.seen[std::min(n, 4u) - 1], r != kNoAttribute)) {
      uint32_t k = 0;
      if (n > 1 && !io.bit(m.first[std::min(n, 4u) - 1], r == 0)) k = 1 + io.uniform(n - 1, r - 1);
      ids[c] = lists.at(v, k);
      continue;
    }
    const bool can_new = used < table, can_old = used > 0;
    if (!can_new && !can_old) return false;
    const bool fresh = can_new && can_old ? io.bit(m.fresh[n > 0], x == used) : can_new;
    x = fresh ? uint32_t(used++) : io.uniform(uint32_t(used), x);
    if (!Io::kEncoding && lists.find(v, x) != kNoAttribute) return false;  // an encoder says "seen"
    lists.add(v, x);
    ids[c] = x;
  }
  return true;
}

// Table values in id order, each predicted by the one before (order-preserving float ints).
template <class Io>
bool code_values(Io& io, std::vector<float>& values, uint64_t table, int dim) {
  auto models = std::make_unique<geom::ResidualModels>();
  int64_t prev[3] = {0, 0, 0};
  if constexpr (!Io::kEncoding) values.clear(), values.reserve(size_t(std::min<uint64_t>(table, 1u << 20)) * dim);
  for (uint64_t i = 0; i < table; ++i) {
    if constexpr (!Io::kEncoding)
      if ((i & 1023) == 0 && io.rc.overrun() > 8) return false;
    int64_t e[3] = {0, 0, 0};
    if constexpr (Io::kEncoding)
      for (int a = 0; a < dim; ++a) e[a] = int64_t(geom::ord(values[dim * i + a])) - prev[a];
    if (!geom::code_residual(io, *models, e)) return false;
    for (int a = 0; a < dim; ++a) {
      const int64_t o = prev[a] + e[a];
      if (o < 0 || o > 0xffffffffll) return false;
      prev[a] = o;
      if constexpr (!Io::kEncoding) values.push_back(geom::unord(uint32_t(o)));
    }
    if (dim < 3 && e[2] != 0) return false;
  }
  return true;
}

struct Attribute {
  const std::vector<float>* values;
  const std::vector<uint32_t>* indices;
  int dim;
};

}  // namespace

bool has_attributes(const Mesh& m) { return !m.texcoord_indices.empty() || !m.normal_indices.empty(); }

std::optional<Status> check_attributes(const Mesh& m) {
  const Attribute all[] = {{&m.texcoords, &m.texcoord_indices, 2}, {&m.normals, &m.normal_indices, 3}};
  const char* names[] = {"texture coordinate", "normal"};
  for (int a = 0; a < 2; ++a) {
    const Attribute& at = all[a];
    if (at.values->size() % at.dim) return make_error(Error::kInvalidArgument, std::string(names[a]) + " table size is not a multiple of its dimension");
    if (at.indices->empty()) continue;
    if (at.indices->size() != m.face_indices.size())
      return make_error(Error::kInvalidArgument, std::string(names[a]) + " indices do not cover every corner");
    const size_t entries = at.values->size() / at.dim;
    if (entries >= kMaxEntries) return make_error(Error::kTooLarge, std::string("too many ") + names[a] + "s");
    for (size_t c = 0; c < at.indices->size(); ++c)
      if ((*at.indices)[c] != kNoAttribute && (*at.indices)[c] >= entries) {
        const size_t f = size_t(std::upper_bound(m.face_offsets.begin(), m.face_offsets.end(), uint32_t(c)) - m.face_offsets.begin()) - 1;
        Status s = make_error(Error::kBadIndex, "face " + std::to_string(f + 1) + " uses " + names[a] + " " +
                                                    std::to_string(uint64_t{(*at.indices)[c]} + 1) + ", which does not exist");
        s.face = int64_t(f);
        return s;
      }
  }
  return std::nullopt;
}

std::vector<uint8_t> encode_attributes(const Mesh& mesh, const DecodedOrder& order,
                                       std::vector<uint32_t>* texcoord_order, std::vector<uint32_t>* normal_order) {
  // Decoded corners: vertex and input corner.
  std::vector<uint32_t> vertex, input_corner;
  vertex.reserve(mesh.face_indices.size()), input_corner.reserve(mesh.face_indices.size());
  for (auto [f, rot] : order.face_order) {
    const uint32_t deg = mesh.face_degree(f);
    for (uint32_t j = 0; j < deg; ++j) {
      const uint32_t c = mesh.face_offsets[f] + (rot + j) % deg;
      input_corner.push_back(c);
      vertex.push_back(order.rank[mesh.face_indices[c]]);
    }
  }
  const size_t vertices = order.rank.empty() ? 0 : *std::max_element(order.rank.begin(), order.rank.end()) + 1;
  core::ByteWriter w;
  const Attribute all[] = {{&mesh.texcoords, &mesh.texcoord_indices, 2}, {&mesh.normals, &mesh.normal_indices, 3}};
  std::vector<uint32_t>* orders[] = {texcoord_order, normal_order};
  w.u8(uint8_t((mesh.texcoord_indices.empty() ? 0 : kTexcoords) | (mesh.normal_indices.empty() ? 0 : kNormals)));
  for (int a = 0; a < 2; ++a) {
    const Attribute& at = all[a];
    if (at.indices->empty()) continue;
    const uint32_t entries = uint32_t(at.values->size() / at.dim);
    // Ids in order of first use along the decoded corners; unused entries last.
    std::vector<uint32_t> id_of(entries, kNoAttribute), table_order;
    std::vector<uint32_t> ids(input_corner.size());
    bool partial = false;
    for (size_t k = 0; k < input_corner.size(); ++k) {
      const uint32_t e = (*at.indices)[input_corner[k]];
      if (e == kNoAttribute) {
        ids[k] = kNoAttribute, partial = true;
        continue;
      }
      if (id_of[e] == kNoAttribute) id_of[e] = uint32_t(table_order.size()), table_order.push_back(e);
      ids[k] = id_of[e];
    }
    for (uint32_t e = 0; e < entries; ++e)
      if (id_of[e] == kNoAttribute) id_of[e] = uint32_t(table_order.size()), table_order.push_back(e);
    std::vector<float> values(at.values->size());
    for (uint32_t i = 0; i < entries; ++i)
      for (int d = 0; d < at.dim; ++d) values[at.dim * i + d] = (*at.values)[at.dim * table_order[i] + d];
    EncodeIo io;
    code_entries(io, vertex, ids, entries, partial, vertices);
    code_values(io, values, entries, at.dim);
    const std::vector<uint8_t> bytes = io.rc.finish();
    w.varint(entries);
    w.u8(partial ? kPartial : 0);
    w.varint(bytes.size());
    w.bytes(bytes);
    if (orders[a]) *orders[a] = std::move(table_order);
  }
  return std::move(w.buffer());
}

std::optional<Status> decode_attributes(std::span<const uint8_t> section, Mesh& mesh) {
  core::ByteReader r(section);
  const uint8_t present = r.u8();
  if (!r.ok()) return make_error(Error::kTruncated, "attribute section truncated");
  if (present & ~(kTexcoords | kNormals)) return make_error(Error::kCorrupt, "unknown attributes");
  std::span<const uint32_t> vertex(mesh.face_indices);
  const size_t vertices = mesh.vertex_count();
  std::vector<float>* tables[] = {&mesh.texcoords, &mesh.normals};
  std::vector<uint32_t>* indices[] = {&mesh.texcoord_indices, &mesh.normal_indices};
  for (int a = 0; a < 2; ++a) {
    if (!(present & (a ? kNormals : kTexcoords))) continue;
    const uint64_t entries = r.varint();
    const uint8_t flags = r.u8();
    const uint64_t size = r.varint();
    if (!r.ok() || size > r.remaining()) return make_error(Error::kTruncated, "attribute section truncated");
    if (entries >= kMaxEntries || (flags & ~kPartial)) return make_error(Error::kCorrupt, "bad attribute header");
    DecodeIo io(r.bytes(size));
    if (!code_entries(io, vertex, *indices[a], entries, flags & kPartial, vertices) ||
        !code_values(io, *tables[a], entries, a ? 3 : 2) || io.failed || io.rc.overrun() > 8)
      return make_error(io.rc.overrun() > 8 ? Error::kTruncated : Error::kCorrupt, "corner attributes corrupt or truncated");
  }
  if (r.remaining()) return make_error(Error::kCorrupt, "bytes after the attributes");
  return std::nullopt;
}

}  // namespace quadzip::attr
