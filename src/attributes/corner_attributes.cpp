#include "attributes/corner_attributes.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/byte_io.h"
#include "core/status.h"
#include "core/twins.h"
#include "entropy/coder_io.h"
#include "geometry/float_grid.h"
#include "geometry/residual_coder.h"

namespace quadzip::attr {

namespace {

using entropy::AdaptiveBit;
using entropy::DecodeIo;
using entropy::EncodeIo;

constexpr uint8_t kTexcoords = 1, kNormals = 2, kPartial = 1, kQuantized = 2;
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

// Table values in id order, on order-preserving float integers. An entry is predicted at the
// corner that first used it, from the corners of that face whose entries are already known:
// the parallelogram of the other three corners of a quad, else the mean of its face
// neighbours, else the previous entry.
template <class Io>
bool code_values(Io& io, std::vector<int64_t>& values, uint64_t table, int dim, int64_t hi, std::span<const uint32_t> ids,
                 std::span<const uint32_t> face_offsets, std::span<const uint32_t> corner_vertex) {
  auto models = std::make_unique<geom::ResidualModels>();
  std::vector<uint32_t> first(size_t(std::min<uint64_t>(table, ids.size())), kNoAttribute), face_of;
  face_of.reserve(ids.size());
  for (size_t f = 0; f + 1 < face_offsets.size(); ++f)
    for (uint32_t k = face_offsets[f]; k < face_offsets[f + 1]; ++k) face_of.push_back(uint32_t(f));
  for (uint32_t k = 0; k < ids.size(); ++k)
    if (ids[k] < first.size() && first[ids[k]] == kNoAttribute) first[ids[k]] = k;
  // Twins of half-edges: corner c runs from its vertex to the next corner's; twin[c] is the
  // corner of the neighbouring face that runs back.
  const auto next_in_face = [&](uint32_t c) {
    const uint32_t f = face_of[c];
    return c + 1 == face_offsets[f + 1] ? face_offsets[f] : c + 1;
  };
  const auto prev_in_face = [&](uint32_t c) {
    const uint32_t f = face_of[c];
    return c == face_offsets[f] ? face_offsets[f + 1] - 1 : c - 1;
  };
  const std::vector<uint32_t> twin =
      core::match_twins(
          uint32_t(ids.size()), [&](uint32_t c) { return corner_vertex[c]; },
          [&](uint32_t c) { return corner_vertex[next_in_face(c)]; })
          .twin;
  std::vector<int64_t>& ord = values;  // the integers (decoding: so far), dim per entry
  if constexpr (!Io::kEncoding) values.clear(), values.reserve(size_t(std::min<uint64_t>(table, 1u << 20)) * dim);
  const auto known = [&](uint32_t k, uint64_t i) { return ids[k] != kNoAttribute && ids[k] < i; };
  for (uint64_t i = 0; i < table; ++i) {
    if constexpr (!Io::kEncoding)
      if ((i & 1023) == 0 && io.rc.overrun() > 8) return false;
    int64_t pred[3] = {0, 0, 0};
    bool have = false;
    if (i < first.size() && first[i] != kNoAttribute) {
      const uint32_t k = first[i], f = face_of[k], start = face_offsets[f], deg = face_offsets[f + 1] - start;
      const uint32_t j = k - start, n1 = start + (j + 1) % deg, n2 = start + (j + deg - 1) % deg;
      if (deg == 4 && known(n1, i) && known(n2, i) && known(start + (j + 2) % 4, i)) {
        const uint32_t o = start + (j + 2) % 4;
        for (int a = 0; a < dim; ++a)
          pred[a] = std::clamp<int64_t>(ord[dim * ids[n1] + a] + ord[dim * ids[n2] + a] - ord[dim * ids[o] + a], 0, hi);
        have = true;
      }
      // Across the edge before the previous corner, into the neighbouring face, if it is not a
      // seam: p + q - g2, and for a quad neighbour 2 p - g3 (the geometry's across-gate terms).
      const uint32_t o2 = prev_in_face(n2), t = deg >= 3 ? twin[o2] : kNoAttribute;
      if (!have && t != kNoAttribute && known(n2, i) && known(o2, i) && ids[t] == ids[n2] &&
          ids[next_in_face(t)] == ids[o2]) {
        const uint32_t g2 = next_in_face(next_in_face(t)), g3 = prev_in_face(t);
        const bool quad = face_offsets[face_of[t] + 1] - face_offsets[face_of[t]] == 4;
        int64_t sum[3] = {0, 0, 0};
        int terms = 0;
        if (known(g2, i)) {
          for (int a = 0; a < dim; ++a) sum[a] += ord[dim * ids[n2] + a] + ord[dim * ids[o2] + a] - ord[dim * ids[g2] + a];
          ++terms;
        }
        if (quad && known(g3, i)) {
          for (int a = 0; a < dim; ++a) sum[a] += 2 * ord[dim * ids[n2] + a] - ord[dim * ids[g3] + a];
          ++terms;
        }
        if (terms) {
          for (int a = 0; a < dim; ++a) {
            const int64_t m = sum[a] >= 0 ? (sum[a] + terms / 2) / terms : -((-sum[a] + terms / 2) / terms);
            pred[a] = std::clamp<int64_t>(m, 0, hi);
          }
          have = true;
        }
      }
      if (have) {
      } else if (known(n1, i) || known(n2, i)) {
        const int count = int(known(n1, i)) + int(known(n2, i));
        for (int a = 0; a < dim; ++a)
          pred[a] = ((known(n1, i) ? ord[dim * ids[n1] + a] : 0) + (known(n2, i) ? ord[dim * ids[n2] + a] : 0)) / count;
        have = true;
      }
    }
    if (!have && i > 0)
      for (int a = 0; a < dim; ++a) pred[a] = ord[dim * (i - 1) + a];
    int64_t e[3] = {0, 0, 0};
    if constexpr (Io::kEncoding)
      for (int a = 0; a < dim; ++a) e[a] = values[dim * i + a] - pred[a];
    if (!geom::code_residual(io, *models, e)) return false;
    for (int a = 0; a < dim; ++a) {
      const int64_t o = pred[a] + e[a];
      if (o < 0 || o > hi) return false;
      if constexpr (!Io::kEncoding) values.push_back(o);
    }
    if (dim < 3 && e[2] != 0) return false;
  }
  return true;
}

// Octahedral map of a direction to [-1, 1]^2 and back (the decoded normal has unit length).
void octahedral(const float n[3], double& u, double& v) {
  const double l1 = std::fabs(double(n[0])) + std::fabs(double(n[1])) + std::fabs(double(n[2]));
  double x = l1 > 0 ? n[0] / l1 : 0, y = l1 > 0 ? n[1] / l1 : 0;
  if (l1 > 0 && n[2] < 0) {
    const double ox = x, oy = y;
    x = (1 - std::fabs(oy)) * (ox < 0 ? -1 : 1), y = (1 - std::fabs(ox)) * (oy < 0 ? -1 : 1);
  }
  u = x, v = y;
}
void from_octahedral(double x, double y, float out[3]) {
  double z = 1 - std::fabs(x) - std::fabs(y);
  if (z < 0) {
    const double ox = x, oy = y;
    x = (1 - std::fabs(oy)) * (ox < 0 ? -1 : 1), y = (1 - std::fabs(ox)) * (oy < 0 ? -1 : 1);
  }
  const double len = std::sqrt(x * x + y * y + z * z);
  out[0] = float(x / len), out[1] = float(y / len), out[2] = float(z / len);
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

std::optional<Status> check_quantizable(const Mesh& m, const Quantization& q) {
  const struct { const std::vector<float>& v; bool on; const char* name; int dim; } all[] = {
      {m.texcoords, q.texcoord_bits && !m.texcoord_indices.empty(), "texture coordinate", 2},
      {m.normals, q.normal_bits && !m.normal_indices.empty(), "normal", 3}};
  for (const auto& a : all)
    if (a.on)
      for (size_t i = 0; i < a.v.size(); ++i)
        if (!std::isfinite(a.v[i]))
          return make_error(Error::kInvalidArgument, std::string(a.name) + " " + std::to_string(i / a.dim + 1) +
                                                         " is not finite and cannot be quantized");
  return std::nullopt;
}

std::vector<uint8_t> encode_attributes(const Mesh& mesh, const DecodedOrder& order, const Quantization& q,
                                       std::vector<uint32_t>* texcoord_order, std::vector<uint32_t>* normal_order,
                                       double* texcoord_error, double* normal_error) {
  // Decoded corners: vertex and input corner.
  std::vector<uint32_t> vertex, input_corner, offsets{0};
  vertex.reserve(mesh.face_indices.size()), input_corner.reserve(mesh.face_indices.size());
  for (auto [f, rot] : order.face_order) {
    const uint32_t deg = mesh.face_degree(f);
    offsets.push_back(offsets.back() + deg);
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
    // Values as integers: order-preserving float bits (lossless), a grid on the bounding box
    // (texture coordinates), or the octahedral square (normals).
    const uint32_t bits = a == 0 ? q.texcoord_bits : q.normal_bits;
    const int qdim = bits && a == 1 ? 2 : at.dim;
    std::vector<int64_t> ints(size_t(entries) * qdim);
    float lo[2] = {0, 0}, step = 1;
    double worst = 0;
    if (bits && a == 0) {
      float hi[2] = {0, 0};
      for (uint32_t i = 0; i < entries; ++i)
        for (int d = 0; d < 2; ++d) {
          const float x = (*at.values)[2 * i + d];
          if (i == 0 || x < lo[d]) lo[d] = x;
          if (i == 0 || x > hi[d]) hi[d] = x;
        }
      const double extent = std::max(double(hi[0]) - lo[0], double(hi[1]) - lo[1]);
      step = extent > 0 ? float(extent / double((uint64_t{1} << bits) - 1)) : 1.0f;
      if (!(step > 0) || !std::isfinite(step)) step = 1.0f;
    }
    const int64_t levels = bits ? int64_t((uint64_t{1} << bits) - 1) : 0;
    for (uint32_t i = 0; i < entries; ++i) {
      const float* x = &(*at.values)[at.dim * size_t{table_order[i]}];
      if (!bits) {
        for (int d = 0; d < at.dim; ++d) ints[at.dim * i + d] = geom::ord(x[d]);
      } else if (a == 0) {
        for (int d = 0; d < 2; ++d) {
          const int64_t v = std::clamp<int64_t>(int64_t(std::nearbyint((double(x[d]) - lo[d]) / double(step))), 0, levels);
          ints[2 * i + d] = v;
          worst = std::max(worst, std::fabs(double(float(double(lo[d]) + double(v) * double(step))) - double(x[d])));
        }
      } else {
        double u, v;
        octahedral(x, u, v);
        ints[2 * i] = std::clamp<int64_t>(int64_t(std::nearbyint((u + 1) / 2 * double(levels))), 0, levels);
        ints[2 * i + 1] = std::clamp<int64_t>(int64_t(std::nearbyint((v + 1) / 2 * double(levels))), 0, levels);
        float back[3];
        from_octahedral(double(ints[2 * i]) / double(levels) * 2 - 1, double(ints[2 * i + 1]) / double(levels) * 2 - 1, back);
        const double len = std::sqrt(double(x[0]) * x[0] + double(x[1]) * x[1] + double(x[2]) * x[2]);
        for (int d = 0; d < 3; ++d) worst = std::max(worst, std::fabs(double(back[d]) - (len > 0 ? x[d] / len : 0.0)));
      }
    }
    if (a == 0 && texcoord_error) *texcoord_error = worst;
    if (a == 1 && normal_error) *normal_error = worst;
    EncodeIo io;
    code_entries(io, vertex, ids, entries, partial, vertices);
    code_values(io, ints, entries, qdim, bits ? levels : 0xffffffffll, ids, offsets, vertex);
    const std::vector<uint8_t> bytes = io.rc.finish();
    w.varint(entries);
    w.u8(uint8_t((partial ? kPartial : 0) | (bits ? kQuantized : 0)));
    if (bits) {
      w.u8(uint8_t(bits));
      if (a == 0) w.f32(lo[0]), w.f32(lo[1]), w.f32(step);
    }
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
    uint32_t bits = 0;
    float lo[2] = {0, 0}, step = 1;
    if (flags & kQuantized) {
      bits = r.u8();
      if (a == 0) lo[0] = r.f32(), lo[1] = r.f32(), step = r.f32();
    }
    const uint64_t size = r.varint();
    if (!r.ok() || size > r.remaining()) return make_error(Error::kTruncated, "attribute section truncated");
    if (entries >= kMaxEntries || (flags & ~(kPartial | kQuantized)) || ((flags & kQuantized) && (bits < 1 || bits > 30)) ||
        !std::isfinite(lo[0]) || !std::isfinite(lo[1]) || !std::isfinite(step))
      return make_error(Error::kCorrupt, "bad attribute header");
    const int dim = a ? 3 : 2, qdim = bits && a == 1 ? 2 : dim;
    const int64_t levels = bits ? int64_t((uint64_t{1} << bits) - 1) : 0;
    DecodeIo io(r.bytes(size));
    std::vector<int64_t> ints;
    if (!code_entries(io, vertex, *indices[a], entries, flags & kPartial, vertices) ||
        !code_values(io, ints, entries, qdim, bits ? levels : 0xffffffffll, *indices[a], mesh.face_offsets,
                     mesh.face_indices) || io.failed ||
        io.rc.overrun() > 8)
      return make_error(io.rc.overrun() > 8 ? Error::kTruncated : Error::kCorrupt, "corner attributes corrupt or truncated");
    std::vector<float>& table = *tables[a];
    table.resize(size_t(entries) * dim);
    for (uint64_t i = 0; i < entries; ++i) {
      if (!bits) {
        for (int d = 0; d < dim; ++d) table[dim * i + d] = geom::unord(uint32_t(ints[dim * i + d]));
      } else if (a == 0) {
        for (int d = 0; d < 2; ++d) table[2 * i + d] = float(double(lo[d]) + double(ints[2 * i + d]) * double(step));
      } else {
        from_octahedral(double(ints[2 * i]) / double(levels) * 2 - 1, double(ints[2 * i + 1]) / double(levels) * 2 - 1,
                        &table[3 * i]);
      }
    }
  }
  if (r.remaining()) return make_error(Error::kCorrupt, "bytes after the attributes");
  return std::nullopt;
}

}  // namespace quadzip::attr
