#include "colors/vertex_colors.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "core/float_grid.h"
#include "entropy/class_tree_residuals.h"

namespace quadzip::color {

namespace {

enum Mode : uint8_t { kFloats = 0, kBytes = 1, kDecimals = 2, kByteFractions = 3 };

// The section's first bytes: the mode, and for modes 2 and 3 the decimals.
struct Head {
  uint8_t mode = kFloats;
  uint32_t decimals = 0;
};
Head read_head(core::ByteReader& r) {
  Head h;
  h.mode = r.u8();
  if (h.mode >= kDecimals) h.decimals = r.u8();
  return h;
}

// The largest value a mode codes (its integers are 0..this).
int64_t mode_max(uint8_t mode) { return mode == kBytes || mode == kByteFractions ? 255 : 0xffffffffll; }

// Mode 3's value of byte k with d decimals: k / 255 as an exporter prints it with d decimals
// ("0.501961" for 128) and a reader parses it back; d = 0: the float quotient k / 255.0f.
// (k 10^d / 255 is never halfway between integers, 255 being odd: every printf rounds alike.)
float byte_fraction(int64_t k, uint32_t d) {
  if (d == 0) return float(k) / 255.0f;
  const int64_t scaled = k * int64_t(core::kPow10[d]);
  return core::decimal_to_float((2 * scaled + 255) / 510, d);
}

float value_of(uint8_t mode, uint32_t d, int64_t n) {
  switch (mode) {
    case kBytes: return float(n);
    case kDecimals: return core::decimal_to_float(n, d);
    case kByteFractions: return byte_fraction(n, d);
    default: return core::unord(uint32_t(n));
  }
}

// The mode's integer for x, or -1 if x is not exactly one of the mode's values (so that the
// decoder's value_of() gives x back bit for bit).
int64_t integer_of(uint8_t mode, uint32_t d, float x) {
  if (mode == kFloats) return int64_t{core::ord(x)};
  if (!(x >= 0) || std::signbit(x)) return -1;  // negative, -0 or NaN
  int64_t n = -1;
  if (mode == kBytes) n = x <= 255 && x == std::floor(x) ? int64_t(x) : -1;
  if (mode == kDecimals) n = double(x) * core::kPow10[d] < double(mode_max(kDecimals)) ? core::decimal_of(x, d) : -1;
  if (mode == kByteFractions) n = x <= 1 ? std::lround(double(x) * 255) : -1;
  return n >= 0 && core::float_bits(value_of(mode, d, n)) == core::float_bits(x) ? n : -1;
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

float quantized_color(float x, bool unit_scale) {
  const double scaled = unit_scale ? double(x) * 255.0 : double(x);
  const double k = std::isnan(scaled) ? 0.0 : std::clamp(std::nearbyint(scaled), 0.0, 255.0);
  return unit_scale ? float(k) / 255.0f : float(k);
}

std::vector<uint8_t> encode_colors(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                                   std::span<const uint32_t> corners, std::span<const uint32_t> offsets,
                                   uint32_t* minor, bool to_bytes, double* max_error) {
  // To bytes: the quantized copy is coded like any input (the byte mode or bytes / 255.0f).
  std::vector<float> quantized;
  if (to_bytes) {
    const bool unit = std::all_of(mesh.colors.begin(), mesh.colors.end(), [](float x) { return !(x > 1); });
    quantized.resize(mesh.colors.size());
    double worst = 0;
    for (size_t i = 0; i < mesh.colors.size(); ++i) {
      quantized[i] = quantized_color(mesh.colors[i], unit);
      if (std::isfinite(mesh.colors[i])) worst = std::max(worst, std::abs(double(quantized[i]) - mesh.colors[i]));
    }
    if (max_error) *max_error = worst;
  }
  const std::vector<float>& colors = to_bytes ? quantized : mesh.colors;
  const Adjacency adj(vertex_order.size(), corners, offsets);
  // The section in one mode, or nothing if a value is not one of the mode's.
  const auto coded_as = [&](uint8_t mode, uint32_t d) -> std::vector<uint8_t> {
    std::vector<int64_t> v(3 * vertex_order.size());
    for (size_t i = 0; i < vertex_order.size(); ++i)
      for (int a = 0; a < 3; ++a)
        if ((v[3 * i + a] = integer_of(mode, d, colors[3 * size_t{vertex_order[i]} + a])) < 0) return {};
    entropy::EncodeIo io;
    code_values(io, v, vertex_order.size(), adj, mode_max(mode));
    const std::vector<uint8_t> coded = io.rc.finish();
    core::ByteWriter w;
    w.u8(mode);
    if (mode >= kDecimals) w.u8(uint8_t(d));
    w.varint(coded.size());
    w.bytes(coded);
    return std::move(w.buffer());
  };
  std::vector<uint8_t> best = coded_as(kBytes, 0);
  if (!best.empty()) return *minor = 4, best;
  best = coded_as(kFloats, 0);
  *minor = 4;
  // OBJ colours are decimal text: often bytes / 255 printed with 6 decimals (MeshLab and most
  // scanners' exporters), else a decimal grid; coded on those, bytes / 255 cost a fifth of
  // their float bits (12,860 -> 2,780 B on a 1,600-vertex field), a grid's integers a few bits
  // less per value. Each candidate is coded in full and kept only if smaller.
  const auto keep_if_smaller = [&](std::vector<uint8_t> other) {
    if (!other.empty() && other.size() < best.size()) best = std::move(other), *minor = 6;
  };
  for (uint32_t d : {6u, 0u, 7u, 5u, 4u, 3u, 8u, 9u, 2u, 1u}) {  // the usual printf precisions first
    std::vector<uint8_t> fractions = coded_as(kByteFractions, d);
    if (!fractions.empty()) {
      keep_if_smaller(std::move(fractions));
      return best;
    }
  }
  // A first guess from a sample (coded_as then checks every value); above 7 decimals the grid
  // is finer than a float's steps in [0.1, 1] and holds nearly any float, so it cannot win.
  const int d = core::smallest_decimal_grid(colors, 4096);
  if (d >= 0 && d <= 7) keep_if_smaller(coded_as(kDecimals, uint32_t(d)));
  return best;
}

std::string describe_colors(std::span<const uint8_t> section) {
  core::ByteReader r(section);
  const auto [mode, d] = read_head(r);
  if (!r.ok() || mode > kByteFractions) return {};
  const std::string decimals = std::to_string(d) + (d == 1 ? " decimal" : " decimals");
  switch (mode) {
    case kBytes: return "bytes";
    case kDecimals: return "decimal grid, " + decimals;
    case kByteFractions: return d ? "bytes / 255, " + decimals : "bytes / 255.0f";
    default: return "floats";
  }
}

std::optional<Status> decode_colors(std::span<const uint8_t> section, Mesh& mesh) {
  core::ByteReader r(section);
  const auto [mode, d] = read_head(r);
  const uint64_t size = r.varint();
  if (!r.ok() || size > r.remaining()) return make_error(Error::kTruncated, "colour section truncated");
  if (mode > kByteFractions) return make_error(Error::kCorrupt, "unknown colour mode");
  if (d > core::kMaxDecimals) return make_error(Error::kCorrupt, "colour decimals above 9");
  entropy::DecodeIo io(r.bytes(size_t(size)));
  if (r.remaining()) return make_error(Error::kCorrupt, "bytes after the colours");
  const size_t vertices = mesh.vertex_count();
  const Adjacency adj(vertices, mesh.face_indices, mesh.face_offsets);
  std::vector<int64_t> v;
  if (!code_values(io, v, vertices, adj, mode_max(mode)) || io.failed || io.rc.overrun() > 8)
    return make_error(io.rc.overrun() > 8 ? Error::kTruncated : Error::kCorrupt, "colours corrupt or truncated");
  mesh.colors.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i) mesh.colors[i] = value_of(mode, d, v[i]);
  return std::nullopt;
}

}  // namespace quadzip::color
