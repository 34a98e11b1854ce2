#include "colors/vertex_colors.h"

#include <cmath>
#include <memory>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "core/float_grid.h"
#include "entropy/class_tree_residuals.h"

namespace quadzip::color {

namespace {

enum Mode : uint8_t { kFloats = 0, kBytes = 1 };

bool all_bytes(std::span<const float> c) {
  for (float x : c)
    if (!(x >= 0 && x <= 255 && x == std::floor(x))) return false;
  return true;
}

// Neighbours of every vertex across face edges (an edge of two faces counts twice).
struct Adjacency {
  std::vector<uint32_t> start, next;
  Adjacency(size_t vertices, std::span<const uint32_t> corners, std::span<const uint32_t> offsets)
      : start(vertices + 1, 0) {
    const size_t faces = offsets.empty() ? 0 : offsets.size() - 1;
    const auto each_edge = [&](auto&& f) {
      for (size_t k = 0; k < faces; ++k)
        for (uint32_t c = offsets[k]; c < offsets[k + 1]; ++c) {
          const uint32_t d = c + 1 == offsets[k + 1] ? offsets[k] : c + 1;
          f(corners[c], corners[d]);
        }
    };
    each_edge([&](uint32_t a, uint32_t b) { ++start[a + 1], ++start[b + 1]; });
    for (size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
    next.resize(start.back());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    each_edge([&](uint32_t a, uint32_t b) { next[fill[a]++] = b, next[fill[b]++] = a; });
  }
};

// Per vertex in order: the truncated mean of its earlier neighbours' values, else the previous
// vertex's, else 0; then the residual triple of geometry section 6.2.
template <class Io>
bool code_values(Io& io, std::vector<int64_t>& v, size_t vertices, const Adjacency& adj, int64_t hi) {
  auto models = std::make_unique<entropy::ResidualModels>();
  if constexpr (!Io::kEncoding) v.assign(3 * vertices, 0);
  for (uint32_t r = 0; r < vertices; ++r) {
    if constexpr (!Io::kEncoding)
      if ((r & 1023) == 0 && io.rc.overrun() > 8) return false;
    int64_t sum[3] = {0, 0, 0}, pred[3] = {0, 0, 0};
    int64_t count = 0;
    for (uint32_t k = adj.start[r]; k < adj.start[r + 1]; ++k)
      if (adj.next[k] < r) {
        for (int a = 0; a < 3; ++a) sum[a] += v[3 * size_t{adj.next[k]} + a];
        ++count;
      }
    for (int a = 0; a < 3; ++a) pred[a] = count ? sum[a] / count : r > 0 ? v[3 * size_t{r - 1} + a] : 0;
    int64_t e[3];
    for (int a = 0; a < 3; ++a) e[a] = Io::kEncoding ? v[3 * size_t{r} + a] - pred[a] : 0;
    if (!entropy::code_residual(io, *models, e)) return false;
    for (int a = 0; a < 3; ++a) {
      const int64_t x = pred[a] + e[a];
      if (x < 0 || x > hi) return false;
      v[3 * size_t{r} + a] = x;
    }
  }
  return true;
}

}  // namespace

std::optional<Status> check_colors(const Mesh& m) {
  if (!m.colors.empty() && m.colors.size() != m.positions.size())
    return make_error(Error::kInvalidArgument, "colors must have 3 values per vertex (" +
                                                   std::to_string(m.vertex_count()) + " vertices, " +
                                                   std::to_string(m.colors.size()) + " values)");
  return std::nullopt;
}

std::vector<uint8_t> encode_colors(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                                   std::span<const uint32_t> corners, std::span<const uint32_t> offsets) {
  const bool bytes = all_bytes(mesh.colors);
  std::vector<int64_t> v(3 * vertex_order.size());
  for (size_t i = 0; i < vertex_order.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const float x = mesh.colors[3 * size_t{vertex_order[i]} + a];
      v[3 * i + a] = bytes ? int64_t(x) : int64_t{core::ord(x)};
    }
  const Adjacency adj(vertex_order.size(), corners, offsets);
  entropy::EncodeIo io;
  code_values(io, v, vertex_order.size(), adj, bytes ? 255 : 0xffffffffll);
  const std::vector<uint8_t> coded = io.rc.finish();
  core::ByteWriter w;
  w.u8(bytes ? kBytes : kFloats);
  w.varint(coded.size());
  w.bytes(coded);
  return std::move(w.buffer());
}

std::optional<Status> decode_colors(std::span<const uint8_t> section, Mesh& mesh) {
  core::ByteReader r(section);
  const uint8_t mode = r.u8();
  const uint64_t size = r.varint();
  if (!r.ok() || size > r.remaining()) return make_error(Error::kTruncated, "colour section truncated");
  if (mode > kBytes) return make_error(Error::kCorrupt, "unknown colour mode");
  entropy::DecodeIo io(r.bytes(size_t(size)));
  if (r.remaining()) return make_error(Error::kCorrupt, "bytes after the colours");
  const size_t vertices = mesh.vertex_count();
  const Adjacency adj(vertices, mesh.face_indices, mesh.face_offsets);
  std::vector<int64_t> v;
  if (!code_values(io, v, vertices, adj, mode == kBytes ? 255 : 0xffffffffll) || io.failed || io.rc.overrun() > 8)
    return make_error(io.rc.overrun() > 8 ? Error::kTruncated : Error::kCorrupt, "colours corrupt or truncated");
  mesh.colors.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i) mesh.colors[i] = mode == kBytes ? float(v[i]) : core::unord(uint32_t(v[i]));
  return std::nullopt;
}

}  // namespace quadzip::color
