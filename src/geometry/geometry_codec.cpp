// Geometry modes. Every mode runs the same predictor and residual coder (predict.h,
// residual_coder.h) on integers or floats, over the decoded topology, so encoder and decoder
// see identical neighbours.
//
// * quantized: Draco's uniform grid on the bounding box, step = largest side / (2^q - 1),
//   q_i = floor((x - min) / step + 0.5); decoded x = (float)(min + q_i * step).
// * float: lossless float32; the residual is ord(x) - ord(prediction), where ord maps float
//   bits to integers in value order.
// * decimal: lossless for files written with d decimals: x = n * 10^-d exactly as the OBJ reader
//   rounds it (one correctly rounded decimal-to-float conversion); values off the grid escape.
// * raw: float32 as stored by formats 1 and 2.
#include "geometry/geometry_codec.h"
#include "geometry/geometry_codec_testing.h"

#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cassert>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <string>
#include <memory>
#include <optional>
#include <type_traits>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"
#include "geometry/predict.h"
#include "core/float_grid.h"
#include "geometry/mirror.h"
#include "geometry/position_store.h"
#include "geometry/pivot_residuals.h"
#include "geometry/plane_residuals.h"
#include "geometry/table_residuals.h"

namespace quadzip::geom {

using namespace core;  // the float grids (core/float_grid.h)
namespace {

using entropy::DecodeIo;
using entropy::EncodeIo;

constexpr uint32_t kNegativeZero = 0x80000000u;  // the bits of -0.0f

// Shared loop: predicts every vertex in decoder order from the values before it and codes the
// residual. `value` maps the stored domain; for the float mode the domain is double.
// The residuals come from adaptive, pivot-binarised models (the bypass bits are on the Io), or
// with use_tables from static tables (table_residuals.h); with adaptive_too both exist, and
// the models code the same classes into the encoder's twin stream (TableUse::kUnlessLarger:
// the smaller coding is kept, see Coder::put). Only the models in use are allocated (14 KB
// for the class trees: a few percent of a small mesh's decode).
struct ModeModels {
  explicit ModeModels(bool use_tables, bool adaptive_too = false) {
    if (use_tables) tables = std::make_unique<TableResiduals>();
    if (!use_tables || adaptive_too) pivot_residual = std::make_unique<PivotResidualModels>();
  }
  std::unique_ptr<PivotResidualModels> pivot_residual;
  std::unique_ptr<TableResiduals> tables;
  entropy::AdaptiveBit escape[3];
  entropy::AdaptiveBit negative_zero;  // an escaped decimal-grid value of grid integer 0 is -0
  entropy::AdaptiveBit mirrored[4];  // [min(candidates, 4) - 1]
  // The triangle terms' mask: [terms - 2][term][whether an earlier term is in].
  entropy::AdaptiveBit triangles[kMaxTriangleTerms - 1][kMaxTriangleTerms][2];
  bool plane = false;  // coding bit 4: residuals across the local plane (integer modes)
  // Isolated vertices predicted by an anchor (coding bit 2): the gap to the previous anchor.
  bool anchored = false;
  entropy::AdaptiveGamma anchor_gap;
  uint32_t last_anchor = 0;
};

// An isolated vertex's anchor (FORMAT.md 6.1 step 0): a referenced vertex at or after the
// previous one's, as the gap to it. The encoder reads it from the topology. False: beyond the
// referenced vertices (corrupt).
template <class Io>
bool code_anchor(Io& io, ModeModels& m, const Topology& t, uint32_t r, uint32_t& anchor) {
  const uint32_t referenced = t.referenced_count();
  uint32_t want = 0;
  if constexpr (Io::kEncoding) want = t.anchors()[r - referenced] - m.last_anchor;
  const uint32_t gap = entropy::code_gamma(io, m.anchor_gap, want);
  if constexpr (!Io::kEncoding)
    if (io.failed) return false;
  if (uint64_t{m.last_anchor} + gap >= referenced) return false;
  anchor = m.last_anchor += gap;
  return true;
}

// Codes which of k >= 2 triangle parallelograms predict a vertex (predict.h's chooser): bit i
// says whether term i is in the mean, in order; the last is implied when no earlier one is in.
// The encoder picks the mask whose residual costs least (residual_bits(prediction), an estimate
// in bits) with the mask's own bits under the current models (Draco's constrained
// multi-parallelogram, over up to 4 terms: 15 masks).
std::atomic<bool> g_first_triangle{false};  // choose_first_triangle_for_testing()

template <class Io, class ResidualBits>
struct TriangleChooser {
  Io& io;
  ModeModels& m;
  ResidualBits residual_bits;  // encoder only
  template <class Mean>
  uint32_t operator()(int k, Mean&& mean) {
    auto& bits = m.triangles[k - 2];
    uint32_t want = 0;
    if constexpr (Io::kEncoding) {
      double best = INFINITY;
      for (uint32_t mask = 1; mask < (1u << k); ++mask) {
        double cost = 0;
        bool any = false;
        for (int i = 0; i + 1 < k || (i < k && any); ++i) {
          const bool in = (mask >> i) & 1;
          const double p1 = double(bits[i][any].p()) / double(entropy::kProbOne);
          cost -= std::log2(in ? p1 : 1 - p1);
          any = any || in;
        }
        if (cost >= best) continue;
        cost += residual_bits(mean(mask).data());
        if (cost < best) best = cost, want = mask;
      }
      if (g_first_triangle) want = 1;
    }
    uint32_t got = 0;
    for (int i = 0; i < k; ++i) {
      if (i + 1 == k && !got) return got | 1u << i;
      if (io.bit(bits[i][got != 0], (want >> i) & 1)) got |= 1u << i;
    }
    return got;
  }
};
template <class Io, class ResidualBits>
TriangleChooser<Io, ResidualBits> triangle_chooser(Io& io, ModeModels& m, ResidualBits bits) {
  return {io, m, bits};
}

// What a residual costs, roughly: its bit length and sign per coordinate (the classes' own
// cost varies less between the candidates than that; weighing the length 0.7 or 1.3 times
// made the corpus scans' geometry 0.1-1 % larger).
inline double residual_estimate(const int64_t e[3]) {
  double bits = 0;
  for (int k = 0; k < 3; ++k) {
    const uint64_t mag = e[k] < 0 ? 0 - uint64_t(e[k]) : uint64_t(e[k]);
    bits += double(std::bit_width(mag)) + (mag != 0);
  }
  return bits;
}

// The adaptive models' half of a twin pass: their decisions go to the twin stream only, and
// the bypass bits, the same for both codings, were written once by the tables' half.
struct TwinOnlyIo {
  static constexpr bool kEncoding = true;
  entropy::RangeEncoder& rc;
  bool bit(entropy::AdaptiveBit& m, bool v) {
    rc.encode(v, m);
    return v;
  }
  uint32_t raw(int, uint32_t v) { return v; }
};

template <class Io>
bool code_position_residual(Io& io, ModeModels& m, int64_t e[3], PredictionKind kind) {
  if (m.tables) {
    if constexpr (Io::kEncoding)
      if (m.pivot_residual) {
        TwinOnlyIo twin{*io.twin};
        int64_t same[3] = {e[0], e[1], e[2]};
        code_pivot_residual(twin, *m.pivot_residual, same, kind);
      }
    return code_table_residual(io, *m.tables, e, kind);
  }
  return code_pivot_residual(io, *m.pivot_residual, e, kind);
}

// Decoding grows the arrays as vertices arrive (the declared count is not backed by data in
// these modes) and stops once the coded data has run out; encoding gets them full.
// The first reservation: vertices the decoded faces reference are backed by data.
template <class Io, class Store>
void reserve_backed(Store& v, const Topology& t, size_t total) {
  if constexpr (!Io::kEncoding) v.reserve(std::min(total, 3 * (size_t{t.referenced_count()} + 65536)));
}
// The encoder's table symbols, exactly (growing by doubling would hold up to twice that at
// the geometry phase's peak).
template <class Io>
void reserve_symbols(ModeModels& m, const Topology& t) {
  if constexpr (Io::kEncoding)
    if (m.tables) m.tables->symbols.reserve(3 * size_t{t.vertex_count()}), m.tables->kinds.reserve(t.vertex_count());
}

template <class Io, class Store>
bool room_for(Io& io, const ModeModels& m, Store& v, uint32_t r, size_t total) {
  if constexpr (!Io::kEncoding) {
    if ((r & 1023) == 0 && (io.ran_out() || (m.tables && m.tables->ran_out()))) return false;
    if (3 * size_t{r} + 3 > v.size())
      v.resize(std::min(total, std::max<size_t>(3 * size_t{r} + 3, 2 * v.size())));
  }
  return true;
}

// The decoder's float values of a decimal grid, when they are derived at the end from grid
// integers decoded in place (IntsInFloats): only the escaped ones (off the grid) are kept.
struct EscapedFloats {
  std::vector<std::pair<size_t, uint32_t>> list;  // value index, float bits
};

// The decoder's escaped float outputs of a decimal grid: written at once, or kept aside.
inline void put_escape(std::vector<float>& raw, size_t i, uint32_t bits) { raw[i] = core::bit_cast<float>(bits); }
inline void put_escape(EscapedFloats& raw, size_t i, uint32_t bits) { raw.list.emplace_back(i, bits); }

// The encoder's estimate, during its pass with mirror copies, of the same section coded without
// them (formats 7 and 8): every vertex's residual, the copies' too (from their predictions,
// which are the same in both passes), runs through format 7's models counting bits instead of
// coding, and the bypass bits the copies would add are counted exactly. Where the section may
// take tables, their symbols are counted per context too: the counts' entropy is less than
// any tables can cost (their bytes left out), so bytes() is what the section takes at least.
struct NoCopyEstimate {
  explicit NoCopyEstimate(bool tables) {
    if (tables) counts.assign(size_t{kTableContexts} * kTableSymbols, 0);
  }
  PivotResidualModels models;
  entropy::AdaptiveBit escape[3];
  double bits = 0;             // range-coded decisions, estimated
  double escape_bits = 0;      // the escape flags among them
  uint64_t copy_raw_bits = 0;  // the copies' sign and low bits
  std::vector<uint32_t> counts;  // [context][symbol] of the table coding, if any
  int prev[3] = {0, 0, 0};       // the table coding's pivots
  struct CostIo {
    static constexpr bool kEncoding = true;
    double& bits;
    bool bit(entropy::AdaptiveBit& m, bool v) {
      const uint32_t p1 = (m.p() + 8) >> 4;  // in 1/4096
      bits += cost()[v ? p1 : 4096 - p1];
      m.update(v);
      return v;
    }
    uint32_t raw(int, uint32_t v) { return v; }
  };
  // -log2 of a probability in 1/4096: one lookup per decision (a log2 each was the cost).
  static const std::array<float, 4097>& cost() {
    static const std::array<float, 4097> table = [] {
      std::array<float, 4097> t{};
      for (int i = 0; i <= 4096; ++i) t[size_t(i)] = float(-std::log2(std::clamp(i, 1, 4095) / 4096.0));
      return t;
    }();
    return table;
  }
  void add(const int64_t e[3], PredictionKind kind, bool copy, const bool* esc) {
    if (esc) {
      CostIo flags{escape_bits};
      for (int k = 0; k < 3; ++k) flags.bit(escape[k], esc[k]);
    }
    CostIo io{bits};
    int64_t same[3] = {e[0], e[1], e[2]};
    code_pivot_residual(io, models, same, kind);
    for (int c = 0; c < 3; ++c) {
      const uint64_t mag = e[c] < 0 ? 0 - uint64_t(e[c]) : uint64_t(e[c]);
      const int k = int(std::bit_width(mag));
      if (copy && k) copy_raw_bits += uint64_t(k >= 2 ? k - 1 : 1);
      if (!counts.empty()) {
        const int ctx = table_context(kind, c, c == 0 ? prev[0] : prev[c - 1]);
        ++counts[size_t(ctx) * kTableSymbols + size_t(table_symbol(k, k >= 2 ? int((mag >> (k - 2)) & 1) : 0))];
        prev[c] = k;
      }
    }
  }
  // At least what the section without copies takes beyond its header: bypass_bytes are the
  // copy pass's own bypass bits (the other vertices' sign, low and escaped bits).
  double bytes(size_t bypass_bytes, bool tables_only) const {
    double classes = bits;
    if (!counts.empty()) {
      double entropy = 0;
      for (size_t ctx = 0; ctx < size_t{kTableContexts}; ++ctx) {
        const uint32_t* c = counts.data() + ctx * kTableSymbols;
        double n = 0;
        for (int s = 0; s < kTableSymbols; ++s) n += c[s];
        for (int s = 0; s < kTableSymbols; ++s)
          if (c[s]) entropy += double(c[s]) * std::log2(n / double(c[s]));
      }
      classes = tables_only ? entropy : std::min(classes, entropy);
    }
    return double(bypass_bytes) + double(copy_raw_bits) / 8 + (classes + escape_bits) / 8;
  }
};

// Decoded values must lie in [lo, hi] (checked at once, so predictor sums cannot overflow).
// free (encoder only, may be empty): vertices whose position the decoder will discard; they
// take their prediction, so their residual is zero. v: a position_store.h integer store.
// raw (decimal grids): the float values; the decoder's output (std::vector<float>, or
// EscapedFloats), for the encoder the input itself (a span: it only reads it, a free vertex's
// own values are local).
template <class Io, class Store, class Raw>
bool code_integers(Io& io, ModeModels& m, const Topology& t, Store& v, bool decimal,
                   uint32_t d, Raw& raw, int64_t lo, int64_t hi, std::span<const uint8_t> free = {},
                   Mirror mirror = {}, NoCopyEstimate* estimate = nullptr, uint32_t vertex_limit = UINT32_MAX) {
  int64_t pred[3], e[3];
  const size_t total = 3 * size_t{t.vertex_count()};
  reserve_backed<Io>(v, t, total);
  reserve_symbols<Io>(m, t);
  constexpr bool kRawArray = std::is_same_v<Raw, std::vector<float>>;
  if constexpr (kRawArray)
    if (decimal) reserve_backed<Io>(raw, t, total);
  std::unique_ptr<MirrorIndex> index;
  if (mirror.axis >= 0) index = std::make_unique<MirrorIndex>(mirror, t.referenced_count());
  const uint32_t end = std::min(t.vertex_count(), vertex_limit);  // the encoder's trials code a prefix
  for (uint32_t r = 0; r < end; ++r) {
    if (!room_for(io, m, v, r, total)) return false;
    if constexpr (kRawArray)
      if (decimal && !room_for(io, m, raw, r, total)) return false;
    if (index) {
      // A mirror copy: a flag, then which candidate partner (no residual, no escapes).
      const std::vector<uint32_t>& cands = index->candidates(t, r);
      if (!cands.empty()) {
        uint32_t want = MirrorIndex::kNone;
        if constexpr (Io::kEncoding) {
          if (!(r < free.size() && free[r])) {
            const uint32_t partner = index->mirror_of(v, r);
            bool on = true;
            for (int k = 0; k < 3 && decimal; ++k) on = on && on_grid(raw[3 * size_t{r} + k], d);
            const auto at = std::find(cands.begin(), cands.end(), partner);
            if (on && partner != MirrorIndex::kNone && at != cands.end()) want = uint32_t(at - cands.begin());
          }
        }
        const size_t nc = std::min<size_t>(cands.size(), 4);
        if (io.bit(m.mirrored[nc - 1], want != MirrorIndex::kNone)) {
          const uint32_t i = io.uniform(uint32_t(cands.size()), want);
          if (i >= cands.size()) return false;
          int64_t q[3];
          index->reflect(v, cands[i], q);
          for (int k = 0; k < 3; ++k) {
            if (q[k] < lo || q[k] > hi) return false;
            v.set(3 * size_t{r} + k, q[k]);
            // (The encoder's copy is exact, q is its own value and raw already its float.)
            // Only a decoder's raw array is written (else derived at the end: not cheap).
            if constexpr (kRawArray)
              if (decimal) raw[3 * size_t{r} + k] = decimal_to_float(q[k], d);
          }
          index->add(v, r);
          if constexpr (Io::kEncoding)
            if (estimate) {  // what this copy would cost as a residual (it is on the grid: no escapes)
              const PredictionKind kind = predict<IntDomain>(t, v, r, pred);
              for (int k = 0; k < 3; ++k) e[k] = v[3 * size_t{r} + k] - pred[k];
              const bool none[3] = {false, false, false};
              estimate->add(e, kind, true, decimal ? none : nullptr);
            }
          continue;
        }
      }
    }
    const bool is_free = Io::kEncoding && r < free.size() && free[r];
    PredictionKind kind = kNeighbours;
    PlaneFrame frame;  // off (the identity) unless coding bit 4 and a normal
    if (m.anchored && r >= t.referenced_count()) {
      uint32_t a;
      if (!code_anchor(io, m, t, r, a)) return false;
      for (int k = 0; k < 3; ++k) pred[k] = v[3 * size_t{a} + k];
    } else {
      // The frame from the predictor's triangles, known before the encoder's chooser asks.
      PlaneTriangles planes;
      bool framed = !m.plane;
      auto frame_now = [&] {
        if (!framed) frame = plane_frame(planes, v), framed = true;
      };
      kind = predict<IntDomain>(t, v, r, pred, triangle_chooser(io, m, [&](const int64_t* p) {
        int64_t miss[3], coded[3];
        for (int k = 0; k < 3; ++k) miss[k] = is_free ? 0 : v[3 * size_t{r} + k] - p[k];
        frame_now();
        to_plane(frame, miss, coded);  // (the identity when off)
        return residual_estimate(coded);
      }), m.plane ? &planes : nullptr);
      frame_now();
    }
    // The encoder's float values of r: its input, or for a free vertex those of its prediction.
    float raw_r[3] = {0, 0, 0};
    if constexpr (Io::kEncoding) {
      for (int k = 0; k < 3; ++k) {
        if (is_free) v.set(3 * size_t{r} + k, std::clamp(pred[k], lo, hi));
        if (decimal) raw_r[k] = is_free ? decimal_to_float(v[3 * size_t{r} + k], d) : raw[3 * size_t{r} + k];
      }
    }
    bool esc[3] = {false, false, false};
    if (decimal)
      for (int k = 0; k < 3; ++k) {
        const bool want = Io::kEncoding && !on_grid(raw_r[k], d);
        esc[k] = io.bit(m.escape[k], want);
      }
    for (int k = 0; k < 3; ++k) e[k] = Io::kEncoding ? v[3 * size_t{r} + k] - pred[k] : 0;
    int64_t coded[3];
    to_plane(frame, e, coded);
    if constexpr (Io::kEncoding)
      if (estimate) estimate->add(coded, kind, false, decimal ? esc : nullptr);
    if (!code_position_residual(io, m, coded, kind)) return false;
    from_plane(frame, coded, e);
    for (int k = 0; k < 3; ++k) {
      if constexpr (!Io::kEncoding) {
        // pred is within [lo, hi] and |e| < 2^62 (the residual coder's bound): no overflow.
        const int64_t x = pred[k] + e[k];
        if (x < lo || x > hi) return false;
        v.set(3 * size_t{r} + k, x);
        if constexpr (kRawArray)
          if (decimal && !esc[k]) raw[3 * size_t{r} + k] = decimal_to_float(x, d);
      }
      if (esc[k]) {
        // An off-grid value: its float bits raw, or at grid integer 0 a bit for -0; its grid
        // integer stays a prediction input.
        if (v[3 * size_t{r} + k] == 0 && io.bit(m.negative_zero, float_bits(raw_r[k]) == kNegativeZero)) {
          if constexpr (!Io::kEncoding) put_escape(raw, 3 * size_t{r} + k, kNegativeZero);
          continue;
        }
        const uint32_t bits = uint32_t(entropy::code_raw(io, 32, float_bits(raw_r[k])));
        if constexpr (!Io::kEncoding) {
          put_escape(raw, 3 * size_t{r} + k, bits);
          v.set(3 * size_t{r} + k, decimal_of(core::bit_cast<float>(bits), d));
        }
      }
    }
    if (index) index->add(v, r);
  }
  return true;
}

template <class Io>
bool code_floats(Io& io, ModeModels& m, const Topology& t, std::vector<float>& p, std::span<const uint8_t> free = {}) {
  const size_t total = 3 * size_t{t.vertex_count()};
  double pred[3];
  int64_t e[3];
  reserve_backed<Io>(p, t, total);
  reserve_symbols<Io>(m, t);
  for (uint32_t r = 0; r < t.vertex_count(); ++r) {
    if (!room_for(io, m, p, r, total)) return false;
    // The prediction reads the floats themselves as doubles (non-finite ones as 0).
    const bool is_free = Io::kEncoding && r < free.size() && free[r];
    PredictionKind kind = kNeighbours;
    if (m.anchored && r >= t.referenced_count()) {
      uint32_t a;
      if (!code_anchor(io, m, t, r, a)) return false;
      const FloatsAsDoubles at(p);
      for (int k = 0; k < 3; ++k) pred[k] = at[3 * size_t{a} + k];
    } else {
      kind = predict<FloatDomain>(t, FloatsAsDoubles(p), r, pred, triangle_chooser(io, m, [&](const double* q) {
        int64_t miss[3];
        for (int k = 0; k < 3; ++k) miss[k] = is_free ? 0 : int64_t{ord(p[3 * size_t{r} + k])} - int64_t{ord(float(q[k]))};
        return residual_estimate(miss);
      }));
    }
    if (is_free)
      for (int k = 0; k < 3; ++k) p[3 * size_t{r} + k] = float(pred[k]);
    for (int k = 0; k < 3; ++k)
      e[k] = Io::kEncoding ? int64_t{ord(p[3 * size_t{r} + k])} - int64_t{ord(float(pred[k]))} : 0;
    if (!code_position_residual(io, m, e, kind)) return false;
    if (!Io::kEncoding)
      for (int k = 0; k < 3; ++k) {
        const int64_t o = int64_t{ord(float(pred[k]))} + e[k];
        if (o < 0 || o > 0xffffffffll) return false;
        p[3 * size_t{r} + k] = unord(uint32_t(o));
      }
  }
  return true;
}

using Box = GridBox;

}  // namespace

GridBox grid_box(std::span<const float> p, unsigned threads) {
  Box b;
  const size_t n = p.size() / 3;
  if (n == 0) return b;
  // Per range of vertices (on threads above 64K vertices: the box comes before any coding
  // starts), merged after: minima and maxima do not depend on the ranges.
  struct Bounds {
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  };
  const size_t ranges = n >= 65536 ? std::min(core::thread_count(threads), 8u) : 1;
  std::vector<Bounds> part(ranges);
  core::parallel_for(ranges, unsigned(ranges), [&](size_t r) {
    // Kept here and stored once: the ranges' bounds share a cache line, and the compiler must
    // store each update (they are floats, as the positions are), so on two threads the box
    // took 6 ms against 3 on one.
    Bounds o;
    for (size_t v = n * r / ranges, end = n * (r + 1) / ranges; v < end; ++v)
      for (int k = 0; k < 3; ++k) {
        const float x = p[3 * v + size_t(k)];
        if (std::isfinite(x)) o.lo[k] = std::min(o.lo[k], x), o.hi[k] = std::max(o.hi[k], x);
      }
    part[r] = o;
  });
  for (int k = 0; k < 3; ++k) {
    float lo = INFINITY, hi = -INFINITY;
    for (const Bounds& o : part) lo = std::min(lo, o.lo[k]), hi = std::max(hi, o.hi[k]);
    if (lo > hi) lo = hi = 0;
    b.min[k] = lo;
    b.extent = std::max(b.extent, float(double(hi) - double(lo)));
  }
  return b;
}

namespace {

double quant_step(const Box& b, uint32_t bits) {
  return b.extent > 0 ? double(b.extent) / double((uint64_t{1} << bits) - 1) : 1.0;
}

// Coordinate i of the positions p on the grid (non-finite values at 0).
int64_t grid_value(std::span<const float> p, size_t i, const Box& b, double step, int64_t top) {
  const double x = std::isfinite(p[i]) ? (double(p[i]) - double(b.min[i % 3])) / step : 0.0;
  return std::clamp<int64_t>(int64_t(std::floor(x + 0.5)), 0, top);
}

// The guaranteed error of a quantized coordinate: half a step, plus half a float32 ulp of the
// largest magnitude in the box, since the decoded value is rounded to a float (from about 20
// bits on that rounding is as large as the half step itself).
double quantized_bound(const Box& b, double step) {
  double big = 0;
  for (float m : b.min) big = std::max({big, std::fabs(double(m)), std::fabs(double(m) + double(b.extent))});
  const float f = float(big);
  return step / 2 + (double(std::nextafter(f, INFINITY)) - double(f)) / 2;
}

// The coder's output: a residual-coding byte (1: the tables and their stream follow it), a
// varint length and the range-coded bytes, then the bypass bits to the end of the section.
// Under TableUse::kUnlessLarger the pass codes both ways at once (twin(): the adaptive
// models' stream beside the tables'; everything else is the same either way) and put() keeps
// the tables only if the section is at most 1 % (plus 64 bytes) larger with them: a second
// pass with the models, as first written, cost a mirror-symmetric scan 40 % of its encode.
struct Coder {
  Coder() { io.bypass = &bits; }
  Coder(const Coder&) = delete;  // io points into *this
  Coder& operator=(const Coder&) = delete;
  entropy::EncodeIo io;
  entropy::BitWriter bits;
  entropy::RangeEncoder adaptive;  // the twin stream
  void twin() { io.twin = &adaptive; }
  void put(core::ByteWriter& out, const ModeModels& m) {
    const std::vector<uint8_t> bypass = bits.finish();
    std::vector<uint8_t> coded = io.rc.finish();
    bool tables = m.tables != nullptr;
    core::ByteWriter tabled;  // the tables and their stream
    if (tables) m.tables->write(tabled);
    if (io.twin && tables) {
      std::vector<uint8_t> other = adaptive.finish();
      const size_t with = tabled.size() + varint_size(coded.size()) + coded.size();
      const size_t without = varint_size(other.size()) + other.size();
      const size_t section = out.size() + 1 + without + bypass.size();  // without tables
      tables = with <= without || 100 * (with - without) <= section + 6400;
      if (!tables) coded.swap(other);
    }
    const bool shared = !tables && m.pivot_residual && m.pivot_residual->shared;
    out.u8(uint8_t((tables ? 1 : 0) | (m.anchored ? kAnchoredBit : 0) | (shared ? kSharedModelsBit : 0) |
                   (m.plane ? kPlaneResidualsBit : 0)));
    if (tables) out.bytes(tabled.buffer());
    out.varint(coded.size());
    out.bytes(coded);
    out.bytes(bypass);
  }
  static size_t varint_size(uint64_t x) {
    size_t n = 1;
    for (; x >= 0x80; x >>= 7) ++n;
    return n;
  }
};

// The mirror field after an integer mode's header: u8 axis + 1 (0: off), then the
// reflection sum as a zigzag varint.
void put_mirror(core::ByteWriter& out, Mirror m) {
  out.u8(uint8_t(m.axis + 1));
  if (m.axis >= 0) out.varint(m.sum >= 0 ? uint64_t(m.sum) << 1 : ((uint64_t(-(m.sum + 1)) << 1) | 1));
}

// A section coded by code(shared) with the residual models of each coordinate and group, and
// (kSharedModelsBit) with one set for all: the smaller. Only adaptive models can be shared, and
// only small meshes gain (a second pass costs them little), so others are coded once. The pass
// without sharing comes first (a caller's estimate rides on it).
std::atomic<SharedModels> g_shared_models{SharedModels::kSmaller};  // choose_shared_models_for_testing()
std::atomic<SharedModels> g_plane_residuals{SharedModels::kSmaller};  // choose_plane_residuals_for_testing()
constexpr uint32_t kPlanePrefix = 4096;  // vertices: the plane residuals' trial (encode_integers)
template <class Code>
std::vector<uint8_t> smaller_of_model_sets(TableUse tables, const Topology& t, Code&& code) {
  const bool adaptive = tables == TableUse::kNo;
  if (adaptive && g_shared_models == SharedModels::kAlways) return code(true);
  std::vector<uint8_t> own = code(false);
  if (!adaptive || g_shared_models == SharedModels::kNever || t.vertex_count() > kSharedModelsUpTo) return own;
  std::vector<uint8_t> shared = code(true);
  return shared.size() < own.size() ? shared : own;
}

// The integer modes' coded data, with mirror copies when they pay: the
// encoder codes with and without them and keeps the copies if at least 1 % smaller. The pass
// with copies comes first and estimates the other (NoCopyEstimate); where the copies are at
// least 6 % smaller than that estimate the other pass is skipped (half of a symmetric scan's
// encode), else both are coded and compared exactly.
// v: int32 for quantized grids (or float: their int32 bits in a float array, IntsInFloats),
// int64 for decimal ones.
template <class Header, class E>
std::vector<uint8_t> encode_integers(TableUse tables, Header header, Topology& t, std::vector<E>& v,
                                     bool decimal, uint32_t d, std::span<const float> p, int64_t lo, int64_t hi,
                                     std::span<const uint8_t> free, bool exact_mirror) {
  const Mirror mirror = find_mirror(IntStoreOf<E>(v));
  auto one_pass = [&](Mirror m, NoCopyEstimate* estimate, size_t* bypass_bytes, bool shared, bool plane,
                      uint32_t vertex_limit = UINT32_MAX) {
    auto models = std::make_unique<ModeModels>(tables != TableUse::kNo, tables == TableUse::kUnlessLarger);
    models->anchored = !t.anchors().empty() && t.referenced_count() > 0;
    if (shared) models->pivot_residual->shared = true;
    models->plane = plane;
    const std::span<const float> raw = p;  // read only (a free vertex's values are local)
    // Encoding changes the values only of free vertices (to their predictions): without any,
    // the pass codes v itself instead of a copy (a second array less at the peak).
    std::vector<E> copy;
    if (!free.empty()) copy = v;
    IntStoreOf<E> store(free.empty() ? v : copy);
    core::ByteWriter out;
    header(out);
    put_mirror(out, m);
    Coder coder;
    if (tables == TableUse::kUnlessLarger) coder.twin();
    code_integers(coder.io, *models, t, store, decimal, d, raw, lo, hi, free, m, estimate, vertex_limit);
    if (bypass_bytes) *bypass_bytes = coder.bits.bytes();
    coder.put(out, *models);
    return std::move(out.buffer());
  };
  // Plane residuals (kPlaneResidualsBit) where they pay: they cost decode time, 5 % of a
  // scan's and of the 1M-quad torus's (whose 0.5 % gain would not be worth it), up to 10 % of a
  // small quad mesh's, so a large section keeps them only if 1 % smaller, a small one (a
  // millisecond's decode) if 0.5 %. A small section is coded both ways, with the model set
  // kept without them. A large one first codes a prefix both ways and follows a clear verdict
  // (3 % smaller, or not 0.5 % smaller; on the corpus the prefix's verdict is the whole
  // section's; half of a regular quad mesh's geometry encode saved), else codes both.
  enum class Plane { kOff, kOn, kBoth, kSmall };
  auto plane_trial = [&](Mirror m, bool shared) {
    if (g_plane_residuals != SharedModels::kSmaller) return g_plane_residuals == SharedModels::kAlways ? Plane::kOn : Plane::kOff;
    const uint32_t prefix = std::max(kPlanePrefix, t.vertex_count() / 16);
    if (t.vertex_count() < 2 * prefix) return Plane::kSmall;
    const size_t off = one_pass(m, nullptr, nullptr, shared, false, prefix).size();
    const size_t on = one_pass(m, nullptr, nullptr, shared, true, prefix).size();
    return 100 * on < 97 * off ? Plane::kOn : 1000 * on > 995 * off ? Plane::kOff : Plane::kBoth;
  };
  auto pass = [&](Mirror m, NoCopyEstimate* estimate, size_t* bypass_bytes) {
    bool first = true, small = false;
    size_t own = SIZE_MAX, shared_size = SIZE_MAX;
    std::vector<uint8_t> best = smaller_of_model_sets(tables, t, [&](bool shared) {
      auto full = [&](bool plane) {
        std::vector<uint8_t> out = one_pass(m, first ? estimate : nullptr, first ? bypass_bytes : nullptr, shared, plane);
        first = false;
        return out;
      };
      const Plane trial = plane_trial(m, shared);
      std::vector<uint8_t> out;
      if (trial == Plane::kBoth) {
        out = full(false);
        std::vector<uint8_t> plane = full(true);
        if (100 * plane.size() < 99 * out.size()) out = std::move(plane);
      } else {
        small = trial == Plane::kSmall;
        out = full(trial == Plane::kOn);
      }
      (shared ? shared_size : own) = out.size();
      return out;
    });
    if (!small) return best;
    std::vector<uint8_t> plane = one_pass(m, nullptr, nullptr, shared_size < own, true);
    return 1000 * plane.size() < 995 * best.size() ? plane : best;
  };
  std::vector<uint8_t> copies;
  if (mirror.axis >= 0) {
    t.complete_all_lists();  // mirror candidates read any vertex's neighbours
    auto estimate = std::make_unique<NoCopyEstimate>(tables != TableUse::kNo);
    size_t bypass = 0;
    copies = pass(mirror, estimate.get(), &bypass);
    // With adaptive models the estimate (without the ~20 header bytes) is within 0.1 % of the
    // real section on the corpus's symmetric meshes above 5 KB; small sections, whose second
    // pass costs nothing, are compared exactly.
    if (!exact_mirror && copies.size() >= 4096) {
      const double without = estimate->bytes(bypass, tables == TableUse::kYes);
      if (100 * double(copies.size()) <= 94 * without) return copies;
    }
  }
  std::vector<uint8_t> plain = pass(Mirror{}, nullptr, nullptr);
  // Copies cost decode time (a hash probe or two per vertex): kept only when 1 % smaller.
  if (!copies.empty() && 100 * copies.size() < 99 * plain.size()) return copies;
  return plain;
}

// Quantized positions. q: where the grid integers go, n values of storage E (int32_t, or float
// for q = p itself: each position becomes its grid value in place).
template <class E>
std::vector<uint8_t> encode_quantized(std::span<const float> p, std::vector<E>& q, Topology& t, uint32_t bits,
                                      GeometryChoice* choice, std::span<const uint8_t> free, TableUse tables,
                                      bool exact_mirror, const GridBox* box = nullptr) {
  const Box b = box ? *box : grid_box(p);
  const double step = quant_step(b, bits);
  const int64_t top = int64_t((uint64_t{1} << bits) - 1);
  IntStoreOf<E> store(q);
  for (size_t i = 0; i < p.size(); ++i) store.set(i, grid_value(p, i, b, step, top));  // read before written
  auto header = [&](core::ByteWriter& out) {
    out.u8(uint8_t(Mode::kQuantized));
    out.u8(uint8_t(bits));
    for (float m : b.min) out.f32(m);
    out.f32(b.extent);
  };
  if (choice) *choice = {Mode::kQuantized, bits, 0, quantized_bound(b, step)};
  std::vector<float> unused;
  return encode_integers(tables, header, t, q, false, 0, unused, 0, top, free, exact_mirror);
}

// exact_mirror: always code both with and without mirror copies to choose (the default skips
// the second where an estimate says the copies win clearly); the tests of that estimate ask.
std::vector<uint8_t> encode_any(std::span<const float> p, Topology& t, uint32_t bits, GeometryChoice* choice,
                                std::span<const uint8_t> free, TableUse tables, bool exact_mirror,
                                const GridBox* box = nullptr) {
  const size_t n = p.size();
  if (bits > 0) {
    std::vector<int32_t> q(n);  // at most 30 bits
    return encode_quantized(p, q, t, bits, choice, free, tables, exact_mirror, box);
  }
  // Lossless: keep the smallest of raw, float and (if the values sit on one) decimal grid.
  // Raw's size is known without writing it.
  const size_t raw_size = 1 + 4 * n;
  std::vector<uint8_t> best;
  GeometryChoice best_choice{Mode::kRaw, 0, 0, 0};
  auto better = [&](size_t size) { return size < (best.empty() ? raw_size : best.size()); };
  {
    std::vector<uint8_t> floats = smaller_of_model_sets(tables, t, [&](bool shared) {
      std::vector<float> copy(p.begin(), p.end());
      auto models = std::make_unique<ModeModels>(tables != TableUse::kNo, tables == TableUse::kUnlessLarger);
      models->anchored = !t.anchors().empty() && t.referenced_count() > 0;
      if (shared) models->pivot_residual->shared = true;
      core::ByteWriter out;
      out.u8(uint8_t(Mode::kFloat));
      Coder coder;
      if (tables == TableUse::kUnlessLarger) coder.twin();
      code_floats(coder.io, *models, t, copy, free);
      coder.put(out, *models);
      return std::move(out.buffer());
    });
    if (better(floats.size())) best = std::move(floats), best_choice = {Mode::kFloat, 0, 0, 0};
  }
  if (const int grid = smallest_decimal_grid(p, 3000); grid >= 0) {
    const uint32_t d = uint32_t(grid);
    auto header = [&](core::ByteWriter& out) {
      out.u8(uint8_t(Mode::kDecimal));
      out.u8(uint8_t(d));
    };
    // The grid values in int32 when they all fit (nearly every file: |x| < 2147 at 6 decimals):
    // stored values, and so predictions, are the same as in int64. Not with free vertices,
    // whose values are clamped predictions (any int64 in the grid's range).
    std::vector<int32_t> narrow;
    bool fits = free.empty();
    if (fits) {
      narrow.resize(n);
      for (size_t i = 0; i < n && fits; ++i) {
        const int64_t x = decimal_of(p[i], d);
        fits = x >= INT32_MIN && x <= INT32_MAX;
        narrow[i] = int32_t(x);
      }
    }
    std::vector<uint8_t> out;
    if (fits) {
      out = encode_integers(tables, header, t, narrow, true, d, p, kDecimalMin, kDecimalMax, free, exact_mirror);
    } else {
      std::vector<int32_t>().swap(narrow);
      std::vector<int64_t> v(n);
      for (size_t i = 0; i < n; ++i) v[i] = decimal_of(p[i], d);
      out = encode_integers(tables, header, t, v, true, d, p, kDecimalMin, kDecimalMax, free, exact_mirror);
    }
    if (better(out.size())) best = std::move(out), best_choice = {Mode::kDecimal, 0, d, 0};
  }
  if (best.empty()) {
    core::ByteWriter raw;
    raw.reserve(raw_size);
    raw.u8(uint8_t(Mode::kRaw));
    for (float x : p) raw.f32(x);
    best = std::move(raw.buffer());
  }
  if (choice) *choice = best_choice;
  return best;
}

// Where the residual-coding byte of a section lies (npos: raw mode, or a header cut short).
size_t coding_byte_at(std::span<const uint8_t> section) {
  core::ByteReader in(section);
  const uint8_t mode = in.u8();
  if (mode == uint8_t(Mode::kQuantized) || mode == uint8_t(Mode::kDecimal)) {
    in.bytes(mode == uint8_t(Mode::kQuantized) ? 17 : 1);  // bits and box, or decimals
    if (in.u8()) in.varint();                               // the mirror field
  } else if (mode != uint8_t(Mode::kFloat)) {
    return std::string::npos;
  }
  return in.ok() && in.remaining() ? in.position() : std::string::npos;
}

// The encoder's choice as its section's coding byte records it (plane residuals: the minor
// version the stream needs).
std::vector<uint8_t> noting_coding(std::vector<uint8_t> section, GeometryChoice* choice) {
  const size_t at = coding_byte_at(section);
  if (choice) choice->plane_residuals = at != std::string::npos && (section[at] & kPlaneResidualsBit);
  return section;
}

}  // namespace

std::vector<uint8_t> encode_geometry(std::span<const float> positions, Topology& t, uint32_t bits,
                                     GeometryChoice* choice, std::span<const uint8_t> free, TableUse tables,
                                     const GridBox* box) {
  return noting_coding(encode_any(positions, t, bits, choice, free, tables, false, box), choice);
}

std::vector<uint8_t> encode_geometry_in_place(std::vector<float>& positions, Topology& t, uint32_t bits,
                                              GeometryChoice* choice, std::span<const uint8_t> free, TableUse tables,
                                              const GridBox* box) {
  if (bits == 0) return noting_coding(encode_any(positions, t, bits, choice, free, tables, false), choice);
  return noting_coding(encode_quantized(positions, positions, t, bits, choice, free, tables, false, box), choice);
}

std::vector<uint8_t> encode_geometry_choosing_mirror_exactly(std::span<const float> positions, Topology& t,
                                                             uint32_t bits, GeometryChoice* choice, TableUse tables) {
  return noting_coding(encode_any(positions, t, bits, choice, {}, tables, true), choice);
}

void choose_first_triangle_for_testing(bool first) { g_first_triangle = first; }
void choose_shared_models_for_testing(SharedModels choice) { g_shared_models = choice; }
void choose_plane_residuals_for_testing(SharedModels choice) { g_plane_residuals = choice; }

bool looks_mirror_symmetric(std::span<const float> p, const GridBox& b, unsigned threads) {
  const double step = quant_step(b, 16);
  std::vector<int32_t> q(p.size());
  const size_t ranges = p.size() >= 3 * 65536 ? std::min(core::thread_count(threads), 8u) : 1;
  core::parallel_for(ranges, unsigned(ranges), [&](size_t r) {
    for (size_t i = p.size() * r / ranges, end = p.size() * (r + 1) / ranges; i < end; ++i)
      q[i] = int32_t(grid_value(p, i, b, step, 65535));
  });
  return find_mirror(q, 0.1, threads).axis >= 0;
}

void grid_to_decoded_positions(std::vector<float>& grid, std::span<const uint8_t> section) {
  core::ByteReader in(section);
  [[maybe_unused]] const uint8_t mode = in.u8();
  assert(mode == uint8_t(Mode::kQuantized));
  Box b;
  const uint32_t bits = in.u8();
  for (float& m : b.min) m = in.f32();
  b.extent = in.f32();
  IntsInFloats store(grid);
  store.dequantize(b.min, quant_step(b, bits));  // as the decoder does
}

bool in_traversal_order(std::span<const uint8_t> section) {
  const size_t at = coding_byte_at(section);
  return at != std::string::npos && (section[at] & kTraversalOrderBit);
}

void mark_traversal_order(std::vector<uint8_t>& section) {
  const size_t at = coding_byte_at(section);
  if (at != std::string::npos) section[at] |= kTraversalOrderBit;
}

CornerLists corner_lists_for(std::span<const uint8_t> section) {
  core::ByteReader in(section);
  const uint8_t mode = in.u8();
  if (mode != uint8_t(Mode::kQuantized) && mode != uint8_t(Mode::kDecimal)) return CornerLists::kPredictor;
  in.bytes(mode == uint8_t(Mode::kQuantized) ? 17 : 1);  // bits and box, or decimals
  const uint8_t axis = in.u8();
  return in.ok() && axis ? CornerLists::kAll : CornerLists::kPredictor;
}

Result<std::vector<float>> decode_geometry(std::span<const uint8_t> section, const Topology& given,
                                           GeometryChoice* choice) {
  core::ByteReader in(section);
  const uint8_t mode = in.u8();
  const size_t nv = given.vertex_count(), n = 3 * nv;
  auto corrupt = [](const char* why) { return make_error(Error::kCorrupt, why); };
  if (!in.ok()) return make_error(Error::kTruncated, "geometry section empty");
  std::vector<float> p;
  if (mode == uint8_t(Mode::kRaw)) {
    if (in.remaining() != 12ull * nv) return corrupt("raw geometry size does not match the vertex count");
    p.resize(n);
    for (float& x : p) x = in.f32();
    if (choice) *choice = {Mode::kRaw, 0, 0, 0};
    return p;
  }
  GeometryChoice c{Mode(mode), 0, 0, 0};
  Box b;
  if (mode == uint8_t(Mode::kQuantized)) {
    c.bits = in.u8();
    for (float& m : b.min) m = in.f32();
    b.extent = in.f32();
    if (!in.ok()) return make_error(Error::kTruncated, "geometry header truncated");
    if (c.bits < 1 || c.bits > 30) return corrupt("quantization bits out of range");
    if (!std::isfinite(b.extent) || b.extent < 0 || !std::isfinite(b.min[0]) ||
        !std::isfinite(b.min[1]) || !std::isfinite(b.min[2]))
      return corrupt("bad bounding box");
  } else if (mode == uint8_t(Mode::kDecimal)) {
    c.decimals = in.u8();
    if (!in.ok()) return make_error(Error::kTruncated, "geometry header truncated");
    if (c.decimals > kMaxDecimals) return corrupt("decimal count out of range");
  } else if (mode != uint8_t(Mode::kFloat)) {
    return corrupt("unknown geometry mode");
  }
  Mirror mirror;
  if (mode != uint8_t(Mode::kFloat)) {
    const uint8_t axis = in.u8();
    if (!in.ok()) return make_error(Error::kTruncated, "geometry header truncated");
    if (axis > 3) return corrupt("bad mirror axis");
    if (axis) {
      const uint64_t z = in.varint();
      if (!in.ok()) return make_error(Error::kTruncated, "geometry header truncated");
      const int64_t sum = (z & 1) ? -int64_t(z >> 1) - 1 : int64_t(z >> 1);
      const bool decimal = mode == uint8_t(Mode::kDecimal);
      const int64_t lo = decimal ? kDecimalMin : 0, hi = decimal ? kDecimalMax : int64_t((uint64_t{1} << c.bits) - 1);
      if (sum < 2 * lo || sum > 2 * hi) return corrupt("mirror plane outside the grid");
      mirror = {axis - 1, sum};
    }
  }
  c.mirror_axis = mirror.axis;
  // Mirror candidates read any vertex's neighbours: all corner lists, if not given.
  std::optional<Topology> all_lists;
  if (mirror.axis >= 0 && given.lists() != CornerLists::kAll)
    all_lists.emplace(given.vertex_count(), given.face_corners(), given.face_offsets());
  const Topology& t = all_lists ? *all_lists : given;
  // The residual coding. The tables are read here (their end is where the coded bytes start)
  // for the first pass, and again from their span for a second one.
  std::span<const uint8_t> table_bytes;
  std::unique_ptr<TableResiduals> first_tables;
  const uint8_t coding = in.u8();
  if (!in.ok()) return make_error(Error::kTruncated, "geometry header truncated");
  if (coding & ~(1 | kTraversalOrderBit | kAnchoredBit | kSharedModelsBit | kPlaneResidualsBit))
    return corrupt("unknown residual coding");
  const bool tables = (coding & 1) != 0, anchored = (coding & kAnchoredBit) != 0;
  const bool shared = (coding & kSharedModelsBit) != 0, plane = (coding & kPlaneResidualsBit) != 0;
  if (plane && mode == uint8_t(Mode::kFloat)) return corrupt("plane residuals in the float mode");
  if (shared && tables) return corrupt("shared residual models with residual tables");
  if (anchored && t.referenced_count() == 0) return corrupt("anchored isolated vertices without referenced ones");
  if (tables) {
    const size_t at = in.position();
    first_tables = std::make_unique<TableResiduals>();
    if (auto bad = first_tables->read(in)) return *bad;
    table_bytes = section.subspan(at, in.position() - at);
  }
  const uint64_t len = in.varint();
  if (!in.ok() || len > in.remaining())
    return make_error(Error::kTruncated, "geometry data truncated");
  const std::span<const uint8_t> coded = in.bytes(len), bypass_bytes = in.bytes(in.remaining());
  // One decoding pass from the start of the data (a decimal grid may need a second, below).
  std::unique_ptr<DecodeIo> io;
  std::unique_ptr<entropy::BitReader> bypass;
  std::unique_ptr<ModeModels> models;
  auto start = [&] {
    io = std::make_unique<DecodeIo>(coded);
    bypass = std::make_unique<entropy::BitReader>(bypass_bytes);
    io->bypass = bypass.get();
    models = std::make_unique<ModeModels>(tables);
    models->anchored = anchored;
    models->plane = plane;
    if (shared) models->pivot_residual->shared = true;
    if (first_tables) {
      models->tables = std::move(first_tables);
    } else if (tables) {
      core::ByteReader again(table_bytes);
      (void)models->tables->read(again);  // read without error above
    }
  };
  start();
  // Arrays grow as vertices are decoded (room_for): the declared count is not trusted.
  bool ok;
  if (mode == uint8_t(Mode::kFloat)) {
    ok = code_floats(*io, *models, t, p);
  } else if (mode == uint8_t(Mode::kDecimal)) {
    // The grid is first decoded in int32, refusing any value beyond it (nearly every file's
    // values fit); only if one does not, or the data is bad, again in int64 over the grid's
    // whole range. Values that fit decode alike either way, so the result is the same.
    // The int32 pass decodes the grid in place in the output floats and derives them at the
    // end (escaped values, off the grid, are kept aside): no second array.
    // QZ_SMALL_DECODER (the browser's build): only the int64 pass, one instantiation of the
    // integer decoder fewer (the same values, as said).
#ifndef QZ_SMALL_DECODER
    {
      IntsInFloats store(p);
      EscapedFloats escaped;
      ok = code_integers(*io, *models, t, store, true, c.decimals, escaped, INT32_MIN, INT32_MAX, {}, mirror);
      if (ok) {
        store.resize(n);
        for (size_t i = 0; i < n; ++i) p[i] = decimal_to_float(store[i], c.decimals);  // read, then written
        for (auto [i, bits] : escaped.list) p[i] = core::bit_cast<float>(bits);
      }
    }
#else
    ok = false;
#endif
    if (!ok) {
      start();
      p.clear();
      std::vector<int64_t> v;
      IntVector<int64_t> store(v);
      ok = code_integers(*io, *models, t, store, true, c.decimals, p, kDecimalMin, kDecimalMax, {}, mirror);
    }
  } else {
    // The grid integers live in the output floats until they are converted in place; the
    // browser's build (QZ_SMALL_DECODER) keeps them in int64 as the decimal grids do, so that
    // the integer decoder is instantiated once, and writes the same floats.
#ifndef QZ_SMALL_DECODER
    IntsInFloats store(p);
#else
    std::vector<int64_t> v;
    IntVector<int64_t> store(v);
#endif
    std::vector<float> unused;
    ok = code_integers(*io, *models, t, store, false, 0, unused, 0, int64_t((uint64_t{1} << c.bits) - 1), {}, mirror);
    if (ok) {
      store.resize(n);
      const double step = quant_step(b, c.bits);
      c.max_error = quantized_bound(b, step);
#ifndef QZ_SMALL_DECODER
      store.dequantize(b.min, step);
#else
      p.resize(n);
      for (size_t i = 0; i < n; ++i) p[i] = grid_float(v[i], b.min[i % 3], step);
#endif
    }
  }
  if (io->ran_out() || (models->tables && models->tables->ran_out()))
    return make_error(Error::kTruncated, "geometry data ends early");
  if (!ok) return corrupt("bad geometry residual");
  if (tables && !models->tables->rans->finished()) return corrupt("geometry table stream not used up exactly");
  c.tables = tables;
  c.shared_models = shared;
  c.plane_residuals = plane;
  c.traversal_order = (coding & kTraversalOrderBit) != 0;
  // The bypass stream is exactly what the residuals read (to the byte).
  if ((bypass->bits_read() + 7) / 8 != bypass->size()) return corrupt("geometry bypass bits left over");
  if (bypass->get(int(8 * bypass->size() - bypass->bits_read())) != 0) return corrupt("geometry bypass padding not zero");
  p.resize(n);  // nv == 0 leaves it empty
  if (choice) *choice = c;
  return p;
}

}  // namespace quadzip::geom
