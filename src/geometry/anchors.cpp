#include "geometry/anchors.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numeric>

namespace quadzip::geom {

namespace {

double coordinate(std::span<const float> p, size_t i) { return std::isfinite(p[i]) ? double(p[i]) : 0.0; }

// Nearest referenced vertex by a uniform grid of about one vertex per cell: rings of cells
// around the query's until the best found is nearer than any unsearched cell.
class NearestGrid {
 public:
  NearestGrid(std::span<const float> p, uint32_t n) : p_(p) {
    for (int k = 0; k < 3; ++k) lo_[k] = INFINITY, hi_[k] = -INFINITY;
    for (uint32_t v = 0; v < n; ++v)
      for (int k = 0; k < 3; ++k) lo_[k] = std::min(lo_[k], at(v, k)), hi_[k] = std::max(hi_[k], at(v, k));
    const double extent = std::max({hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2], 1e-30});
    cell_ = extent / std::max(1.0, std::cbrt(double(n)));
    size_t cells = 1;
    for (int k = 0; k < 3; ++k) {
      dim_[k] = uint32_t(std::clamp((hi_[k] - lo_[k]) / cell_, 0.0, 1023.0)) + 1;
      cells *= dim_[k];
    }
    start_.assign(cells + 1, 0);
    std::vector<uint32_t> cell_of(n);
    for (uint32_t v = 0; v < n; ++v) ++start_[(cell_of[v] = uint32_t(index(cell(v, 0), cell(v, 1), cell(v, 2)))) + 1];
    for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    members_.resize(n);
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t v = 0; v < n; ++v) members_[fill[cell_of[v]]++] = v;
  }
  // The nearest (then lowest) referenced vertex to vertex q's position. Rings of cells cost
  // their area; past 4,096 cells (a point far from the mesh) a scan of all is as cheap.
  uint32_t nearest(uint32_t q) const {
    const int64_t c[3] = {cell(q, 0), cell(q, 1), cell(q, 2)};
    double best = INFINITY;
    uint32_t found = 0;
    auto consider = [&](uint32_t v) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += (at(v, k) - at(q, k)) * (at(v, k) - at(q, k));
      if (d < best || (d == best && v < found)) best = d, found = v;
    };
    auto visit = [&](int64_t x, int64_t y, int64_t z) {
      if (x < 0 || y < 0 || z < 0 || x >= dim_[0] || y >= dim_[1] || z >= dim_[2]) return;
      const size_t i = index(x, y, z);
      for (uint32_t j = start_[i]; j < start_[i + 1]; ++j) consider(members_[j]);
    };
    const int64_t rings = int64_t(std::max({dim_[0], dim_[1], dim_[2]}));
    size_t cells = 0;
    for (int64_t r = 0; r <= rings; ++r) {
      for (int64_t x = c[0] - r; x <= c[0] + r; ++x)
        for (int64_t y = c[1] - r; y <= c[1] + r; ++y) {
          if (std::abs(x - c[0]) == r || std::abs(y - c[1]) == r) {
            for (int64_t z = c[2] - r; z <= c[2] + r; ++z) visit(x, y, z);
            cells += size_t(2 * r + 1);
          } else {
            visit(x, y, c[2] - r), visit(x, y, c[2] + r);
            cells += 2;
          }
        }
      if (best <= (double(r) * cell_) * (double(r) * cell_)) break;  // nothing nearer further out
      if (cells > 4096) {
        for (uint32_t v = 0; v < members_.size(); ++v) consider(v);
        break;
      }
    }
    return found;
  }

 private:
  double at(uint32_t v, int k) const { return coordinate(p_, 3 * size_t{v} + size_t(k)); }
  int64_t cell(uint32_t v, int k) const {
    return std::clamp<int64_t>(int64_t(std::floor((at(v, k) - lo_[k]) / cell_)), 0, int64_t(dim_[k]) - 1);
  }
  size_t index(int64_t x, int64_t y, int64_t z) const { return (size_t(x) * dim_[1] + size_t(y)) * dim_[2] + size_t(z); }
  std::span<const float> p_;
  double lo_[3], hi_[3], cell_ = 1;
  uint32_t dim_[3] = {1, 1, 1};
  std::vector<uint32_t> start_, members_;
};

// About what a residual costs: per coordinate the bit length of the difference on a grid of
// 2^16 steps of the box, and a sign.
double residual_bits(std::span<const float> p, uint32_t a, uint32_t b, double unit) {
  double bits = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = std::fabs(coordinate(p, 3 * size_t{a} + size_t(k)) - coordinate(p, 3 * size_t{b} + size_t(k))) / unit;
    bits += 1 + (d >= 1 ? std::log2(d) + 1 : 0);
  }
  return bits;
}

}  // namespace

Anchoring anchor_isolated(std::span<const float> p, uint32_t referenced) {
  const uint32_t nv = uint32_t(p.size() / 3);
  if (referenced == 0 || referenced >= nv) return {};
  const NearestGrid grid(p, referenced);
  std::vector<uint32_t> nearest(nv - referenced);
  for (uint32_t i = 0; i < nearest.size(); ++i) nearest[i] = grid.nearest(referenced + i);
  Anchoring out;
  out.order.resize(nearest.size());
  std::iota(out.order.begin(), out.order.end(), 0u);
  std::stable_sort(out.order.begin(), out.order.end(), [&](uint32_t a, uint32_t b) { return nearest[a] < nearest[b]; });
  out.anchors.reserve(nearest.size());
  for (uint32_t i : out.order) out.anchors.push_back(nearest[i]);
  // Pays? Against each isolated vertex predicted by the one before it, as they are.
  double lo = INFINITY, hi = -INFINITY;
  for (size_t i = 0; i < p.size(); ++i) lo = std::min(lo, coordinate(p, i)), hi = std::max(hi, coordinate(p, i));
  const double unit = std::max(hi - lo, 1e-30) / 65536;
  double before = 0, anchored = 0;
  for (uint32_t i = 0; i < nearest.size(); ++i) before += residual_bits(p, referenced + i, referenced + i - 1, unit);
  for (size_t j = 0; j < out.order.size(); ++j) {
    const uint32_t gap = out.anchors[j] - (j ? out.anchors[j - 1] : 0);
    anchored += 2 * double(std::bit_width(gap + 1u)) - 1 + residual_bits(p, referenced + out.order[j], out.anchors[j], unit);
  }
  if (anchored >= before) return {};
  return out;
}

}  // namespace quadzip::geom
