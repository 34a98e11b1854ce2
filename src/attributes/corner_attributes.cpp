#include "attributes/corner_attributes.h"

#include <algorithm>
#include <cstring>
#include <bit>
#include <cmath>
#include <memory>
#include <string>
#include <unordered_map>

#include "attributes/geometric_prediction.h"
#include "attributes/recency_ranks.h"
#include "core/byte_io.h"
#include "core/status.h"
#include "core/corners.h"
#include "entropy/coder_io.h"
#include "core/float_grid.h"
#include "entropy/class_tree_residuals.h"
#include "entropy/gamma.h"

namespace quadzip::attr {

namespace {

using entropy::AdaptiveBit;
using entropy::DecodeIo;
using entropy::EncodeIo;

constexpr uint8_t kTexcoords = 1, kNormals = 2, kPartial = 1, kQuantized = 2, kGeometric = 4, kFaceGuess = 8,
                  kSamePosition = 16, kValueRepeats = 32, kDecimal = 64;
// An entry may repeat the value of one of the last kSamePositionLook entries first used at a
// vertex of the same position (FORMAT.md 8.2): a vertex split per face or seam (Blender's PLY,
// flat shading) keeps its UV on most copies. The bound keeps a hostile group O(1) per entry.
constexpr int kSamePositionLook = 8;
constexpr uint64_t kMaxEntries = uint64_t{1} << 28;
// A table's entries beyond the corners are bounded by the coded bytes (FORMAT.md 8), so that a
// forged section of a few bytes cannot make the decoder hold 2^28 entries: an entry costs at
// least one adaptive decision, a few ten-thousandths of a bit at the models' limit, so the
// encoder pads with zeros (never read) where many unused or repeated entries would pass it.
constexpr uint64_t kEntriesPerByte = 64;

uint64_t entries_allowed(size_t corners, uint64_t coded_bytes) { return corners + kEntriesPerByte * (coded_bytes + 1); }

struct Models {
  AdaptiveBit has, seen[4], first[4], fresh[2];
};

// Per vertex, the entries used at it so far, in order of first use there: slots sized by the
// vertex's corner count, searched directly while short (the common case: a handful of corners)
// and through a hash of (vertex, entry) once a list grows long, so that every operation is
// O(1) even at a vertex of a million corners (a hostile fan) and the hash stays small.
struct VertexLists {
  static constexpr uint32_t kShort = 16;
  std::vector<uint32_t> start, count, slot;
  std::unordered_map<uint64_t, uint32_t> rank;  // only for vertices with more than kShort entries
  VertexLists(size_t vertices, std::span<const uint32_t> corner_vertex) : start(vertices + 1, 0), count(vertices, 0) {
    for (uint32_t v : corner_vertex) ++start[v + 1];
    for (size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
    slot.resize(corner_vertex.size());
  }
  static uint64_t key(uint32_t v, uint32_t x) { return uint64_t{v} << 32 | x; }
  // Position of x in v's list, or kNoAttribute.
  uint32_t find(uint32_t v, uint32_t x) const {
    if (count[v] <= kShort) {
      for (uint32_t r = 0; r < count[v]; ++r)
        if (slot[start[v] + r] == x) return r;
      return kNoAttribute;
    }
    const auto it = rank.find(key(v, x));
    return it == rank.end() ? kNoAttribute : it->second;
  }
  uint32_t at(uint32_t v, uint32_t r) const { return slot[start[v] + r]; }
  void add(uint32_t v, uint32_t x) {  // at most once per corner of v
    slot[start[v] + count[v]++] = x;
    if (count[v] == kShort + 1) {
      for (uint32_t r = 0; r < count[v]; ++r) rank.emplace(key(v, slot[start[v] + r]), r);
    } else if (count[v] > kShort + 1) {
      rank.emplace(key(v, x), count[v] - 1);
    }
  }
};

using core::Corners;

// The entry of every corner (ids in order of first use) given each corner's vertex.
// edge_seams (minor 2): before the per-vertex lists, the entry across an already coded
// neighbouring face's edge at the corner is tried (seams run along edges).
template <class Io>
bool code_entries(Io& io, const Corners& cs, std::vector<uint32_t>& ids, uint64_t table, bool partial, size_t vertices,
                  bool edge_seams, bool face_guess) {
  Models m;
  AdaptiveBit match[6];
  std::span<const uint32_t> corner_vertex = cs.vertex;
  VertexLists lists(vertices, corner_vertex);
  uint64_t used = 0;
  if constexpr (!Io::kEncoding) ids.assign(corner_vertex.size(), kNoAttribute);
  for (uint32_t c = 0; c < corner_vertex.size(); ++c) {
    if constexpr (!Io::kEncoding)
      if ((c & 1023) == 0 && io.rc.overrun() > 8) return false;
    const uint32_t v = corner_vertex[c];
    uint32_t x = Io::kEncoding ? ids[c] : 0;
    if (partial && !io.bit(m.has, x != kNoAttribute)) {
      ids[c] = kNoAttribute;
      continue;
    }
    if (edge_seams) {
      const uint32_t f = cs.face_of[c], p = cs.prev(c), ta = cs.twin[p], tb = cs.twin[c];
      // A: the edge from the previous corner (coded unless c starts its face); B: the outgoing edge.
      const bool a = ta != kNoAttribute && cs.face_of[ta] < f && p < c && ids[ta] != kNoAttribute;
      const bool b = tb != kNoAttribute && cs.face_of[tb] < f && ids[cs.next(tb)] != kNoAttribute;
      const bool a_matched = a && ids[cs.next(ta)] == ids[p];
      uint32_t guess = kNoAttribute;
      int ctx = 0;
      if (a_matched) guess = ids[ta], ctx = 0;
      else if (b) guess = ids[cs.next(tb)], ctx = a ? 1 : 2;
      else if (a) guess = ids[ta], ctx = 3;
      if (guess != kNoAttribute && io.bit(match[ctx], x == guess)) {
        ids[c] = guess;
        continue;
      }
      // Then (flag bit 3) the face's own previous corner's: a value per face (flat shading:
      // a normal per face, which the edges' guesses never are) costs a bit, not its index.
      if (face_guess && p < c && ids[p] != kNoAttribute && ids[p] != guess &&
          io.bit(match[guess == kNoAttribute ? 5 : 4], x == ids[p])) {
        ids[c] = ids[p];
        continue;
      }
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

// Residuals of the geometric predictors: the residual coder of 6.2 with the class tree's
// context taken from how much the candidate predictions disagreed (`spread`, 0..9) instead of
// the previous entry, and for the second component also from the first one's class.
struct SpreadModels {
  static constexpr int kSpreads = 10;
  AdaptiveBit cls[3][kSpreads * 4][64];
  AdaptiveBit refine[3][entropy::kMaxClass + 1];
};
template <class Io>
bool code_spread_residual(Io& io, SpreadModels& m, int spread, int64_t e[3]) {
  int first_class = 0;
  for (int c = 0; c < 3; ++c) {
    const int ctx = spread * 4 + (c == 0 ? 0 : 1 + std::min(first_class, 2));
    const int k = entropy::code_value(io, m.cls[c][ctx], m.refine[c], e[c]);
    if (k < 0) return false;
    if (c == 0) first_class = k;
  }
  return true;
}

// How table integers map to values, for the geometric predictors: positions empty means the
// minor-version-1 predictor only.
struct ValueSpace {
  std::span<const float> positions;  // decoded, in decoded vertex order
  bool normals = false, quantized = false;
  int64_t levels = 0;  // quantized: the largest integer
  int decimals = -1;   // lossless on a decimal grid: integers n + kDecimalOffset for n 10^-decimals
};
constexpr int64_t kDecimalOffset = core::kDecimalMax;

Uv uv_of(std::span<const int64_t> ord, uint32_t id, const ValueSpace& s) {
  if (s.quantized) return {double(ord[2 * size_t{id}]), double(ord[2 * size_t{id} + 1])};
  if (s.decimals >= 0)
    return {double(ord[2 * size_t{id}] - kDecimalOffset) / core::kPow10[s.decimals],
            double(ord[2 * size_t{id} + 1] - kDecimalOffset) / core::kPow10[s.decimals]};
  return {double(core::unord(uint32_t(ord[2 * size_t{id}]))), double(core::unord(uint32_t(ord[2 * size_t{id} + 1])))};
}
int64_t int_of(double x, const ValueSpace& s) {
  if (s.quantized) return int64_t(std::nearbyint(std::clamp(x, 0.0, double(s.levels))));
  if (s.decimals >= 0) return core::decimal_of(float(x), uint32_t(s.decimals)) + kDecimalOffset;
  return core::ord(float(x));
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
int64_t octahedral_level(double u, int64_t levels) {
  return std::clamp<int64_t>(int64_t(std::nearbyint((u + 1) / 2 * double(levels))), 0, levels);
}

// Work bounds per entry (a hostile stream may give one entry to a million corners or faces).
constexpr uint32_t kMaxCorners = 16, kMaxEdges = 6;
constexpr int kMaxCandidates = 16;
constexpr double kQuadWeight = 4;  // an affine quad fit counts as four unfoldings (measured)

// Entry i from the positions (docs/FORMAT.md 8.2): texture coordinates as the mean of one
// prediction per face that uses i and has two known corners next to it (affine quad, or the
// triangle rule on the best known edge); normals as the direction of the sum of those faces'
// Newell normals. False: no such face, use the minor-1 predictor.
int predict_geometric(uint64_t i, std::span<const uint32_t> by_id, std::span<const uint32_t> by_id_start,
                      std::span<const uint32_t> ids, const Corners& cs, std::span<const Vec3> face_normals,
                      std::span<const int64_t> ord, const ValueSpace& s, int64_t hi, int64_t pred[3]) {
  const std::vector<uint32_t>& face_of = cs.face_of;
  std::span<const uint32_t> face_offsets = cs.offsets, corner_vertex = cs.vertex;
  const auto next = [&](uint32_t c) { return cs.next(c); };
  const auto known = [&](uint32_t k) { return ids[k] != kNoAttribute && ids[k] < i; };
  const auto pos = [&](uint32_t k) { return position(s.positions, corner_vertex[k]); };
  if (s.normals) {
    Vec3 sum;
    const uint32_t end = std::min(by_id_start[i + 1], by_id_start[i] + kMaxCorners);
    for (uint32_t t = by_id_start[i]; t < end; ++t) {
      const Vec3 n = face_normals[face_of[by_id[t]]];
      sum.x += n.x, sum.y += n.y, sum.z += n.z;
    }
    const double len = std::sqrt(dot(sum, sum));
    if (!(len > 0) || !std::isfinite(len)) return 0;
    const float n[3] = {float(sum.x / len), float(sum.y / len), float(sum.z / len)};
    if (s.quantized) {
      double u, v;
      octahedral(n, u, v);
      pred[0] = octahedral_level(u, s.levels), pred[1] = octahedral_level(v, s.levels);
    } else {
      for (int a = 0; a < 3; ++a)
        pred[a] = std::clamp<int64_t>(s.decimals >= 0 ? core::decimal_of(n[a], uint32_t(s.decimals)) + kDecimalOffset : core::ord(n[a]), 0, hi);
    }
    return 1;
  }
  double su = 0, sv = 0, wsum = 0;
  int count = 0;
  Uv cand[kMaxCandidates];
  const uint32_t end = std::min(by_id_start[i + 1], by_id_start[i] + kMaxCorners);
  for (uint32_t t = by_id_start[i]; t < end; ++t) {
    const uint32_t k = by_id[t], f = face_of[k], start = face_offsets[f], deg = face_offsets[f + 1] - start;
    const uint32_t j = k - start, n1 = start + (j + 1) % deg, n2 = start + (j + deg - 1) % deg;
    const uint32_t nn1 = start + (j + 2) % deg;
    Uv out;
    if (deg == 4 && known(n1) && known(n2) && known(nn1)) {
      if (affine_quad(pos(k), pos(n1), pos(nn1), pos(n2), uv_of(ord, ids[n1], s), uv_of(ord, ids[nn1], s),
                      uv_of(ord, ids[n2], s), out) && count < kMaxCandidates) {
        cand[count++] = out, su += kQuadWeight * out.u, sv += kQuadWeight * out.v, wsum += kQuadWeight;
      }
    }
    // Every known edge of the face away from k whose neighbour across it is not a seam: the
    // affine map of the edge and the neighbour's next corner, unfolded across the edge.
    uint32_t edges = 0;
    for (uint32_t x = n1; x != k && next(x) != k && edges < kMaxEdges; x = next(x), ++edges) {
      const uint32_t y = next(x), tw = cs.twin[x];
      if (!known(x) || !known(y) || tw == kNoAttribute) continue;
      if (ids[tw] != ids[y] || ids[next(tw)] != ids[x]) continue;
      uint32_t steps = 0;
      for (uint32_t g = next(next(tw)); g != tw && steps < kMaxEdges; g = next(g), ++steps) {
        if (known(g) && count < kMaxCandidates &&
            unfold_across(pos(x), pos(y), pos(g), pos(k), uv_of(ord, ids[x], s), uv_of(ord, ids[y], s),
                          uv_of(ord, ids[g], s), out))
          cand[count++] = out, su += out.u, sv += out.v, wsum += 1;
      }
    }
  }
  if (!count) return 0;
  const double u = su / wsum, v = sv / wsum;
  if (!std::isfinite(u) || !std::isfinite(v)) return 0;
  pred[0] = std::clamp<int64_t>(int_of(u, s), 0, hi), pred[1] = std::clamp<int64_t>(int_of(v, s), 0, hi);
  if (count == 1) return 1;
  // How much the candidates disagree, in table integers: the context of the residual.
  int64_t spread = 0;
  for (int c = 0; c < count; ++c)
    for (const int64_t q : {int_of(cand[c].u, s) - pred[0], int_of(cand[c].v, s) - pred[1]})
      spread = std::max(spread, q < 0 ? -q : q);
  return 2 + std::min(int(std::bit_width(uint64_t(spread))), 7);
}

// Table values in id order, on order-preserving float integers. An entry is predicted at the
// corner that first used it, from the corners of that face whose entries are already known:
// the parallelogram of the other three corners of a quad, else the mean of its face
// neighbours, else the previous entry.
// Per vertex, a group of the vertices at the same (bit-equal) position, or kNoAttribute if
// none shares it; empty if no two vertices do.
std::vector<uint32_t> position_groups(std::span<const float> positions) {
  const size_t nv = positions.size() / 3;
  std::unordered_map<uint64_t, uint32_t> first;  // hash of the position -> first vertex
  std::vector<uint32_t> group(nv, kNoAttribute);
  bool any = false;
  for (uint32_t v = 0; v < nv; ++v) {
    uint32_t b[3];
    std::memcpy(b, &positions[3 * size_t{v}], sizeof b);
    const uint64_t h = (uint64_t{b[0]} * 0x9e3779b97f4a7c15ull) ^ (uint64_t{b[1]} * 0xc2b2ae3d27d4eb4full) ^ b[2];
    const auto [it, fresh] = first.try_emplace(h, v);
    if (fresh) continue;
    const uint32_t u = it->second;
    if (std::memcmp(&positions[3 * size_t{u}], &positions[3 * size_t{v}], sizeof b) != 0) continue;  // a hash clash
    group[u] = group[v] = u, any = true;
  }
  if (!any) group.clear();
  return group;
}

// Value repeats (flag bit 5): a table may hold one value at several entries (mirror copies,
// flat regions, an exporter's per-object tables); such an entry codes how many distinct
// values were used since its value was last used (an adaptive Elias-gamma of the
// move-to-front rank) instead of a residual. Per entry its distinct value's id; the encoder
// finds ids by a hash of the value.
struct ValueRepeats {
  RecencyRanks ranks;
  std::vector<uint32_t> id_of_entry, entry_of_id;
  std::unordered_map<uint64_t, std::vector<uint32_t>> ids_by_hash;  // encoding only
  entropy::AdaptiveBit repeated[2];
  entropy::AdaptiveGamma rank;
  bool last = false;
  static uint64_t hash(const int64_t* v, int dim) {
    uint64_t h = 0x9e3779b97f4a7c15ull;
    for (int a = 0; a < dim; ++a) h = (h ^ uint64_t(v[a])) * 0xff51afd7ed558ccdull;
    return h ^ (h >> 31);
  }
  // Encoding: the id of an earlier entry whose value equals entry i's (same(i, j)), or kNoAttribute.
  template <class Same>
  uint32_t find(const std::vector<int64_t>& values, uint32_t i, int dim, Same&& same) const {
    const auto it = ids_by_hash.find(hash(&values[dim * size_t{i}], dim));
    if (it != ids_by_hash.end())
      for (const uint32_t id : it->second)
        if (same(i, entry_of_id[id])) return id;
    return kNoAttribute;
  }
  // Entry i took a value not seen before (encoding: v is it).
  void add_new(uint32_t i, const int64_t* v, int dim, bool encoding) {
    const uint32_t id = ranks.add();
    entry_of_id.push_back(i), id_of_entry.push_back(id);
    if (encoding) ids_by_hash[hash(v, dim)].push_back(id);
  }
  // Entry i repeated distinct value id.
  void add_repeat(uint32_t id) {
    ranks.touch(id);
    id_of_entry.push_back(id);
  }
};

// Lossless values on a decimal grid (flag bit 6): the integer of value n 10^-d (as an OBJ
// reader rounds the text) is n + kDecimalOffset, so that predictions are linear in the value,
// which float bits are not (a UV grid in steps of 0.01, a normal's 6-digit components). A
// component off the grid escapes as in the positions' decimal mode (FORMAT.md 6.3): an adaptive
// bit per component, then -0 by a bit, else its 32 raw bits.
struct DecimalTable {
  uint32_t decimals = 0;
  std::vector<float> floats;  // the values in id order: encoding, the input; decoding, the output
  entropy::AdaptiveBit escape[3], negative_zero;
};

template <class Io>
bool code_values(Io& io, std::vector<int64_t>& values, uint64_t table, int dim, int64_t hi, std::span<const uint32_t> ids,
                 const Corners& cs, const ValueSpace& space, bool same_position = false, bool value_repeats = false,
                 DecimalTable* decimal = nullptr) {
  auto models = std::make_unique<entropy::ResidualModels>();
  // Whether entries i and j hold the same value (the encoder's question; on a decimal grid the
  // floats decide, since an escaped -0 or off-grid value shares its integer with another).
  const auto same = [&](uint32_t i, uint32_t j) {
    if (!std::equal(&values[dim * size_t{i}], &values[dim * size_t{i}] + dim, &values[dim * size_t{j}])) return false;
    if (!decimal) return true;
    for (int a = 0; a < dim; ++a)
      if (core::float_bits(decimal->floats[dim * size_t{i} + a]) != core::float_bits(decimal->floats[dim * size_t{j} + a]))
        return false;
    return true;
  };
  // Decoding: entry i copies entry j's value (integers, and floats on a decimal grid).
  const auto copy = [&](uint32_t j) {
    for (int a = 0; a < dim; ++a) values.push_back(values[dim * size_t{j} + a]);
    if (decimal)
      for (int a = 0; a < dim; ++a) decimal->floats.push_back(decimal->floats[dim * size_t{j} + a]);
  };
  std::unique_ptr<ValueRepeats> repeats_of_values;
  if (value_repeats) repeats_of_values = std::make_unique<ValueRepeats>();
  // Same-position repeats: per group its latest entry, per entry the group's one before.
  std::vector<uint32_t> group, latest, before;
  entropy::AdaptiveBit repeats[2];
  bool last_repeated = false;
  if (same_position) {
    group = position_groups(space.positions);
    if (!group.empty()) latest.assign(group.size(), kNoAttribute);
  }
  auto spread_models = std::make_unique<SpreadModels>();
  std::span<const uint32_t> face_offsets = cs.offsets, corner_vertex = cs.vertex;
  const std::vector<uint32_t>& face_of = cs.face_of;
  const std::vector<uint32_t>& twin = cs.twin;
  std::vector<uint32_t> first(size_t(std::min<uint64_t>(table, ids.size())), kNoAttribute);
  for (uint32_t k = 0; k < ids.size(); ++k)
    if (ids[k] < first.size() && first[ids[k]] == kNoAttribute) first[ids[k]] = k;
  // With positions: every corner of each entry, by id (counting sort), and normals the faces'.
  const bool geometric = !space.positions.empty();
  std::vector<Vec3> face_normals;
  if (geometric && space.normals) {
    face_normals.resize(face_offsets.size() - 1);
    for (size_t f = 0; f + 1 < face_offsets.size(); ++f)
      add_face_normal(space.positions, corner_vertex.subspan(face_offsets[f], face_offsets[f + 1] - face_offsets[f]),
                      face_normals[f]);
  }
  std::vector<uint32_t> by_id_start, by_id;
  if (geometric) {
    by_id_start.assign(first.size() + 1, 0);
    for (uint32_t x : ids)
      if (x < first.size()) ++by_id_start[x + 1];
    for (size_t i = 0; i < first.size(); ++i) by_id_start[i + 1] += by_id_start[i];
    by_id.resize(by_id_start.back());
    std::vector<uint32_t> fill(by_id_start.begin(), by_id_start.end() - 1);
    for (uint32_t k = 0; k < ids.size(); ++k)
      if (ids[k] < first.size()) by_id[fill[ids[k]]++] = k;
  }
  std::vector<int64_t>& ord = values;  // the integers (decoding: so far), dim per entry
  if constexpr (!Io::kEncoding) values.clear(), values.reserve(size_t(std::min<uint64_t>(table, 1u << 20)) * dim);
  const auto known = [&](uint32_t k, uint64_t i) { return ids[k] != kNoAttribute && ids[k] < i; };
  for (uint64_t i = 0; i < table; ++i) {
    if constexpr (!Io::kEncoding)
      if ((i & 1023) == 0 && io.rc.overrun() > 8) return false;
    int64_t pred[3] = {0, 0, 0};
    bool have = false;
    int candidates = 0;
    if (geometric && i < first.size() && first[i] != kNoAttribute)
      have = (candidates = predict_geometric(i, by_id, by_id_start, ids, cs, face_normals, ord, space, hi, pred)) > 0;
    if (!have && i < first.size() && first[i] != kNoAttribute) {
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
      const uint32_t o2 = cs.prev(n2), t = deg >= 3 ? twin[o2] : kNoAttribute;
      if (!have && t != kNoAttribute && known(n2, i) && known(o2, i) && ids[t] == ids[n2] &&
          ids[cs.next(t)] == ids[o2]) {
        const uint32_t g2 = cs.next(cs.next(t)), g3 = cs.prev(t);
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
    // A value an entry at the same position has: a bit, then which of the distinct ones.
    const uint32_t g = !latest.empty() && i < first.size() && first[i] != kNoAttribute ? group[corner_vertex[first[i]]] : kNoAttribute;
    if (g != kNoAttribute) {
      uint32_t distinct[kSamePositionLook];
      int n = 0;
      for (uint32_t x = latest[g], looked = 0; x != kNoAttribute && looked < kSamePositionLook; x = before[x], ++looked) {
        bool seen = false;
        for (int c = 0; c < n && !seen; ++c) seen = std::equal(&ord[dim * size_t{x}], &ord[dim * size_t{x}] + dim, &ord[dim * size_t{distinct[c]}]);
        if (!seen) distinct[n++] = x;
      }
      int want = -1;
      if constexpr (Io::kEncoding)
        for (int c = 0; c < n && want < 0; ++c)
          if (same(uint32_t(i), distinct[c])) want = c;
      bool repeated = false;
      if (n > 0) {
        repeated = io.bit(repeats[last_repeated], want >= 0);
        last_repeated = repeated;
      }
      before.resize(size_t(i) + 1, kNoAttribute);
      before[i] = latest[g], latest[g] = uint32_t(i);
      if (repeated) {
        const uint32_t c = io.uniform(uint32_t(n), uint32_t(want));
        if constexpr (!Io::kEncoding) copy(distinct[c]);
        if (repeats_of_values) repeats_of_values->add_repeat(repeats_of_values->id_of_entry[distinct[c]]);
        continue;
      }
    }
    if (ValueRepeats* vr = repeats_of_values.get(); vr && vr->ranks.size() > 0) {
      const uint32_t id = Io::kEncoding ? vr->find(values, uint32_t(i), dim, same) : kNoAttribute;
      vr->last = io.bit(vr->repeated[vr->last], id != kNoAttribute);
      if (vr->last) {
        const uint32_t r = entropy::code_gamma(io, vr->rank, Io::kEncoding ? vr->ranks.rank(id) : 0);
        if (r >= vr->ranks.size()) return false;
        const uint32_t found = vr->ranks.at(r);
        if constexpr (!Io::kEncoding) copy(vr->entry_of_id[found]);
        vr->add_repeat(found);
        continue;
      }
    }
    int64_t e[3] = {0, 0, 0};
    if constexpr (Io::kEncoding)
      for (int a = 0; a < dim; ++a) e[a] = values[dim * i + a] - pred[a];
    if (geometric ? !code_spread_residual(io, *spread_models, candidates, e) : !entropy::code_residual(io, *models, e))
      return false;
    for (int a = 0; a < dim; ++a) {
      const int64_t o = pred[a] + e[a];
      if (o < 0 || o > hi) return false;
      if constexpr (!Io::kEncoding) values.push_back(o);
    }
    if (dim < 3 && e[2] != 0) return false;
    if (decimal) {
      for (int a = 0; a < dim; ++a) {
        const int64_t n = values[dim * i + a] - kDecimalOffset;
        const float x = Io::kEncoding ? decimal->floats[dim * i + a] : 0.0f;
        const bool off_grid = Io::kEncoding && !core::on_grid(x, decimal->decimals);
        float out = 0;
        if (!io.bit(decimal->escape[a], off_grid)) {
          out = core::decimal_to_float(n, decimal->decimals);
        } else if (n == 0 && io.bit(decimal->negative_zero, core::float_bits(x) == 0x80000000u)) {
          out = -0.0f;
        } else {
          out = core::bit_cast<float>(uint32_t(entropy::code_raw(io, 32, core::float_bits(x))));
        }
        if constexpr (!Io::kEncoding) decimal->floats.push_back(out);
      }
    }
    if (repeats_of_values) repeats_of_values->add_new(uint32_t(i), &values[dim * i], dim, Io::kEncoding);
  }
  return true;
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

// Whether two entries of a table (dim integers each) hold the same value.
bool repeats_a_value(const std::vector<int64_t>& ints, int dim) {
  std::unordered_map<uint64_t, std::vector<uint32_t>> by_hash;
  for (uint32_t i = 0; i < ints.size() / dim; ++i) {
    std::vector<uint32_t>& same = by_hash[ValueRepeats::hash(&ints[dim * size_t{i}], dim)];
    for (const uint32_t j : same)
      if (std::equal(&ints[dim * size_t{i}], &ints[dim * size_t{i}] + dim, &ints[dim * size_t{j}])) return true;
    same.push_back(i);
  }
  return false;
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
                                       std::span<const float> positions, uint32_t* minor,
                                       std::vector<uint32_t>* texcoord_order, std::vector<uint32_t>* normal_order,
                                       double* texcoord_error, double* normal_error) {
  if (minor) *minor = 1;
  // Vertices at one position (split per face or seam) let entries repeat each other's values.
  const bool same_position = !positions.empty() && !position_groups(positions).empty();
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
  const Corners corners(vertex, offsets);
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
    // Lossless on a decimal grid too, where the table has one (kept if smaller).
    const int grid = bits ? -1 : core::smallest_decimal_grid(*at.values);
    std::vector<int64_t> decimal_ints;
    DecimalTable decimal_input;
    if (grid >= 0) {
      decimal_input.decimals = uint32_t(grid);
      decimal_input.floats.resize(size_t(entries) * at.dim);
      decimal_ints.resize(size_t(entries) * at.dim);
      for (uint32_t i = 0; i < entries; ++i)
        for (int d = 0; d < at.dim; ++d) {
          const float x = (*at.values)[at.dim * size_t{table_order[i]} + d];
          decimal_input.floats[at.dim * size_t{i} + d] = x;
          decimal_ints[at.dim * size_t{i} + d] = core::decimal_of(x, uint32_t(grid)) + kDecimalOffset;
        }
    }
    for (uint32_t i = 0; i < entries; ++i) {
      const float* x = &(*at.values)[at.dim * size_t{table_order[i]}];
      if (!bits) {
        for (int d = 0; d < at.dim; ++d) ints[at.dim * i + d] = core::ord(x[d]);
      } else if (a == 0) {
        for (int d = 0; d < 2; ++d) {
          const int64_t v = std::clamp<int64_t>(int64_t(std::nearbyint((double(x[d]) - lo[d]) / double(step))), 0, levels);
          ints[2 * i + d] = v;
          worst = std::max(worst, std::fabs(double(float(double(lo[d]) + double(v) * double(step))) - double(x[d])));
        }
      } else {
        double u, v;
        octahedral(x, u, v);
        ints[2 * i] = octahedral_level(u, levels), ints[2 * i + 1] = octahedral_level(v, levels);
        float back[3];
        from_octahedral(double(ints[2 * i]) / double(levels) * 2 - 1, double(ints[2 * i + 1]) / double(levels) * 2 - 1, back);
        const double len = std::sqrt(double(x[0]) * x[0] + double(x[1]) * x[1] + double(x[2]) * x[2]);
        for (int d = 0; d < 3; ++d) worst = std::max(worst, std::fabs(double(back[d]) - (len > 0 ? x[d] / len : 0.0)));
      }
    }
    if (a == 0 && texcoord_error) *texcoord_error = worst;
    if (a == 1 && normal_error) *normal_error = worst;
    // Both predictors, with and without value repeats where the table has any, on float bits
    // and on the decimal grid where there is one; the smallest.
    std::vector<uint8_t> bytes;
    bool geometric = false, value_repeats = false, on_decimals = false;
    const bool has_repeats = repeats_a_value(ints, qdim);
    for (bool with_decimals : {false, true}) {
      if (with_decimals && grid < 0) break;
      for (bool with_positions : {false, true}) {
        if (with_positions && positions.empty()) break;
        for (bool with_repeats : {false, true}) {
          if (with_repeats && !has_repeats) break;
          ValueSpace space;
          if (with_positions) space = {positions, a == 1, bits != 0, levels, with_decimals ? grid : -1};
          EncodeIo io;
          code_entries(io, corners, ids, entries, partial, vertices, with_positions, with_positions);
          DecimalTable decimal;
          if (with_decimals) decimal.decimals = uint32_t(grid), decimal.floats = decimal_input.floats;
          code_values(io, with_decimals ? decimal_ints : ints, entries, qdim,
                      bits ? levels : with_decimals ? 2 * kDecimalOffset : 0xffffffffll, ids, corners, space,
                      with_positions && same_position, with_repeats, with_decimals ? &decimal : nullptr);
          std::vector<uint8_t> b = io.rc.finish();
          if (bytes.empty() || b.size() < bytes.size())
            bytes = std::move(b), geometric = with_positions, value_repeats = with_repeats, on_decimals = with_decimals;
        }
      }
    }
    if (geometric && minor) *minor = 2;
    if (entries > entries_allowed(corners.vertex.size(), bytes.size()))
      bytes.resize(size_t((entries - corners.vertex.size() + kEntriesPerByte - 1) / kEntriesPerByte), 0);
    w.varint(entries);
    w.u8(uint8_t((partial ? kPartial : 0) | (bits ? kQuantized : 0) | (geometric ? kGeometric | kFaceGuess : 0) |
                 (geometric && same_position ? kSamePosition : 0) | (value_repeats ? kValueRepeats : 0) |
                 (on_decimals ? kDecimal : 0)));
    if (on_decimals) w.u8(uint8_t(grid));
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

std::pair<TableCoding, TableCoding> describe_attributes(std::span<const uint8_t> section) {
  std::pair<TableCoding, TableCoding> out;
  core::ByteReader r(section);
  const uint8_t present = r.u8();
  for (int a = 0; a < 2 && r.ok(); ++a) {
    if (!(present & (a ? kNormals : kTexcoords))) continue;
    TableCoding& t = a ? out.second : out.first;
    r.varint();
    const uint8_t flags = r.u8();
    uint32_t decimals = 0, bits = 0;
    if (flags & kDecimal) decimals = r.u8();
    if (flags & kQuantized) {
      bits = r.u8();
      if (a == 0) r.f32(), r.f32(), r.f32();
    }
    const uint64_t size = r.varint();
    if (!r.ok() || size > r.remaining()) break;
    r.bytes(size);
    t.bytes = size_t(size);
    t.words = (flags & kQuantized) ? (a ? "octahedral, " : "quantized, ") + std::to_string(bits) + " bits"
              : (flags & kDecimal)  ? "lossless on a decimal grid of " + std::to_string(decimals) + " digits"
                                    : std::string("lossless float bits");
    if (flags & kGeometric) t.words += ", predicted from the surface";
    if (flags & kSamePosition) t.words += ", same-position repeats";
    if (flags & kValueRepeats) t.words += ", value repeats";
  }
  return out;
}

std::optional<Status> decode_attributes(std::span<const uint8_t> section, Mesh& mesh) {
  core::ByteReader r(section);
  const uint8_t present = r.u8();
  if (!r.ok()) return make_error(Error::kTruncated, "attribute section truncated");
  if (present & ~(kTexcoords | kNormals)) return make_error(Error::kCorrupt, "unknown attributes");
  const Corners corners(mesh.face_indices, mesh.face_offsets);
  const size_t vertices = mesh.vertex_count();
  std::vector<float>* tables[] = {&mesh.texcoords, &mesh.normals};
  std::vector<uint32_t>* indices[] = {&mesh.texcoord_indices, &mesh.normal_indices};
  for (int a = 0; a < 2; ++a) {
    if (!(present & (a ? kNormals : kTexcoords))) continue;
    const uint64_t entries = r.varint();
    const uint8_t flags = r.u8();
    uint32_t bits = 0, decimals = 0;
    float lo[2] = {0, 0}, step = 1;
    if (flags & kDecimal) decimals = r.u8();
    if (flags & kQuantized) {
      bits = r.u8();
      if (a == 0) lo[0] = r.f32(), lo[1] = r.f32(), step = r.f32();
    }
    const uint64_t size = r.varint();
    if (!r.ok() || size > r.remaining()) return make_error(Error::kTruncated, "attribute section truncated");
    if (entries >= kMaxEntries || entries > entries_allowed(corners.vertex.size(), size) ||
        (flags & ~(kPartial | kQuantized | kGeometric | kFaceGuess | kSamePosition | kValueRepeats | kDecimal)) ||
        ((flags & kDecimal) && ((flags & kQuantized) || decimals > core::kMaxDecimals)) ||
        ((flags & (kFaceGuess | kSamePosition)) && !(flags & kGeometric)) || ((flags & kQuantized) && (bits < 1 || bits > 30)) ||
        !std::isfinite(lo[0]) || !std::isfinite(lo[1]) || !std::isfinite(step))
      return make_error(Error::kCorrupt, "bad attribute header");
    const int dim = a ? 3 : 2, qdim = bits && a == 1 ? 2 : dim;
    const int64_t levels = bits ? int64_t((uint64_t{1} << bits) - 1) : 0;
    DecodeIo io(r.bytes(size));
    std::vector<int64_t> ints;
    const bool on_decimals = (flags & kDecimal) != 0;
    ValueSpace space;
    if (flags & kGeometric) space = {mesh.positions, a == 1, bits != 0, levels, on_decimals ? int(decimals) : -1};
    DecimalTable decimal;
    decimal.decimals = decimals;
    if (!code_entries(io, corners, *indices[a], entries, flags & kPartial, vertices, flags & kGeometric, flags & kFaceGuess) ||
        !code_values(io, ints, entries, qdim, bits ? levels : on_decimals ? 2 * kDecimalOffset : 0xffffffffll,
                     *indices[a], corners, space, (flags & kSamePosition) != 0, (flags & kValueRepeats) != 0,
                     on_decimals ? &decimal : nullptr) ||
        io.failed ||
        io.rc.overrun() > 8)
      return make_error(io.rc.overrun() > 8 ? Error::kTruncated : Error::kCorrupt, "corner attributes corrupt or truncated");
    std::vector<float>& table = *tables[a];
    if (on_decimals) {
      table = std::move(decimal.floats);
      continue;
    }
    table.resize(size_t(entries) * dim);
    for (uint64_t i = 0; i < entries; ++i) {
      if (!bits) {
        for (int d = 0; d < dim; ++d) table[dim * i + d] = core::unord(uint32_t(ints[dim * i + d]));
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
