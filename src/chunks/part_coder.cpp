#include "chunks/part_coder.h"

#include <algorithm>
#include <utility>

#include "core/poles.h"
#include "core/status.h"

namespace quadzip::chunks {

constexpr uint32_t kNone = kNoLocal;

void split_fans(PartMesh& part) {
  Mesh& m = part.mesh;
  const uint32_t nv = uint32_t(part.input.size());
  std::vector<uint32_t> start(nv + 2, 0), corner;
  for (uint32_t v : m.face_indices) ++start[v + 2];
  for (size_t v = 2; v < start.size(); ++v) start[v] += start[v - 1];
  corner.resize(m.face_indices.size());
  for (uint32_t f = 0; f < m.face_count(); ++f)
    for (uint32_t i = m.face_offsets[f]; i < m.face_offsets[f + 1]; ++i) corner[start[m.face_indices[i] + 1]++] = i;
  std::vector<uint32_t> face_of(m.face_indices.size());
  for (uint32_t f = 0; f < m.face_count(); ++f)
    for (uint32_t i = m.face_offsets[f]; i < m.face_offsets[f + 1]; ++i) face_of[i] = f;
  auto neighbours = [&](uint32_t c, uint32_t out[2]) {
    const uint32_t f = face_of[c], b = m.face_offsets[f], k = m.face_offsets[f + 1] - b;
    out[0] = m.face_indices[b + (c - b + k - 1) % k];
    out[1] = m.face_indices[b + (c - b + 1) % k];
  };
  std::vector<uint32_t> fan, fresh;  // union-find over one vertex's corners; a fan's new vertex
  std::vector<std::pair<uint32_t, uint32_t>> by_neighbour;  // (neighbour, corner), at a pole
  for (uint32_t v = 0; v < nv; ++v) {
    const uint32_t b = start[v], n = start[v + 1] - b;
    if (n < 2) continue;
    fan.resize(n);
    for (uint32_t i = 0; i < n; ++i) fan[i] = i;
    auto root = [&](uint32_t i) {
      while (fan[i] != i) i = fan[i] = fan[fan[i]];
      return i;
    };
    // Two corners are in one fan if they share a neighbour (an edge at v).
    if (n <= core::kPoleEntries) {
      for (uint32_t i = 0; i < n; ++i) {
        uint32_t a[2];
        neighbours(corner[b + i], a);
        for (uint32_t j = i + 1; j < n; ++j) {
          uint32_t c[2];
          neighbours(corner[b + j], c);
          if (a[0] == c[0] || a[0] == c[1] || a[1] == c[0] || a[1] == c[1]) fan[root(j)] = root(i);
        }
      }
    } else {  // a pole: its corners by neighbour, sorted (pairs of corners took 8 s at a 200k-fan)
      by_neighbour.clear();
      for (uint32_t i = 0; i < n; ++i) {
        uint32_t a[2];
        neighbours(corner[b + i], a);
        by_neighbour.push_back({a[0], i}), by_neighbour.push_back({a[1], i});
      }
      std::sort(by_neighbour.begin(), by_neighbour.end());
      for (size_t k = 1; k < by_neighbour.size(); ++k)
        if (by_neighbour[k].first == by_neighbour[k - 1].first) {
          const uint32_t x = root(by_neighbour[k - 1].second), y = root(by_neighbour[k].second);
          fan[std::max(x, y)] = std::min(x, y);
        }
    }
    // The fan of the first corner keeps v; each other fan gets a new vertex, in the order of
    // their first corners.
    fresh.assign(n, kNone);  // per fan root: its new vertex
    const uint32_t first_fan = root(0);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t r = root(i);
      if (r == first_fan) continue;
      if (fresh[r] == kNone) {
        fresh[r] = uint32_t(part.input.size());
        part.input.push_back(part.input[v]);
        for (int k = 0; k < 3; ++k) m.positions.push_back(m.positions[3 * size_t{v} + k]);
      }
      m.face_indices[corner[b + i]] = fresh[r];
    }
  }
}

CodedPart code_part(PartMesh part, const PartRules& rules) {
  const EncodeOptions& options = rules.options;
  const stream::PolygonParams& params = rules.params;
  CodedPart out;
  // Border copies are dropped by the decoder. Quantized, they are coded at their true
  // positions (on the shared grid they decode exactly as their vertex does): at their
  // predictions they would cost nothing, but their neighbours would predict from garbage,
  // which cost more on every irregular mesh we tried, and coding both ways doubles the
  // geometry's encode for 0.06 %. Lossless, a true position costs a float residual, and both
  // ways pay (1-1.5 % on the corpus scans in parts; docs/JOURNAL.md): the geometry coder
  // keeps the smaller, as for a repaired mesh's copies.
  const bool drop_copies = options.quantization_bits == 0;
  std::vector<uint8_t> droppable;
  if (!params.droppable.empty() || drop_copies) {
    droppable.resize(part.input.size());
    for (size_t i = 0; i < droppable.size(); ++i)
      droppable[i] = (drop_copies && i >= part.owned) || (!params.droppable.empty() && params.droppable[part.input[i]]);
  }
  stream::PolygonParams pp;
  pp.want_cost = params.want_cost;
  pp.want_positions = params.want_positions;
  pp.droppable = droppable;
  pp.box = options.quantization_bits ? &rules.box : nullptr;
  pp.tables = rules.tables;
  auto code = stream::code_polygon(part.mesh, options, pp);
  if (!code.ok()) {
    out.error = code.status();
  } else if (code.value().format != kFormatMajor) {
    out.error = make_error(Error::kInvalidArgument, "a part needs the thesis's stream");
  } else {
    out.code = std::move(code).value();
    out.input = std::move(part.input);
    out.owned = part.owned;
  }
  return out;
}

PartAssembler::PartAssembler(uint64_t vertex_count, bool want_orders, bool want_positions)
    : want_orders_(want_orders), want_positions_(want_positions), global_(vertex_count, kNone) {
  code_.minor = 5;
  if (want_orders_) code_.order.vertex_order.reserve(vertex_count);
  if (want_positions_) code_.decoded_positions.reserve(3 * vertex_count);
}

void PartAssembler::add(CodedPart& c, uint32_t first_input_face, std::span<const uint32_t> input_faces) {
  // Global ids, part by part: the owned vertices in each part's decoded order, then the copies'
  // targets.
  const std::vector<uint32_t>& order = c.code.order.vertex_order;
  for (uint32_t d = 0; d < order.size(); ++d) {
    const uint32_t local = order[d];
    if (local >= c.owned) continue;
    global_[c.input[local]] = next_global_++;
    if (want_orders_) code_.order.vertex_order.push_back(c.input[local]);
    if (want_positions_)
      code_.decoded_positions.insert(code_.decoded_positions.end(), c.code.decoded_positions.begin() + 3 * size_t{d},
                                     c.code.decoded_positions.begin() + 3 * size_t{d} + 3);
  }
  std::vector<Copy>& copies = stitch_.copies.emplace_back();
  for (uint32_t d = 0; d < order.size(); ++d)
    if (order[d] >= c.owned) copies.push_back({d, global_[c.input[order[d]]]});
  if (want_orders_)
    for (auto [f, rot] : c.code.order.face_order)
      code_.order.face_order.push_back({input_faces.empty() ? first_input_face + f : input_faces[f], rot});
  if (first_) code_.choice = c.code.choice, first_ = false;
  code_.bytes_connectivity += c.code.bytes_connectivity;
  code_.bytes_geometry += c.code.bytes_geometry;
  code_.cost.opcodes += c.code.cost.opcodes, code_.cost.holes += c.code.cost.holes, code_.cost.aux += c.code.cost.aux;
  code_.choice.max_error = std::max(code_.choice.max_error, c.code.choice.max_error);
  code_.choice.tables |= c.code.choice.tables;
  code_.choice.plane_residuals |= c.code.choice.plane_residuals;
  code_.minor = std::max(code_.minor, c.code.minor);
  for (stream::OwnedSection& s : c.code.sections) part_sections_.push_back(std::move(s));
  c = CodedPart{};  // its arrays are done with
}

stream::PolygonCode PartAssembler::finish() {
  code_.parts = parts();
  code_.sections.push_back({SectionId::kParts, write_stitch(stitch_)});
  code_.bytes_connectivity += code_.sections.back().bytes.size();
  for (stream::OwnedSection& s : part_sections_) code_.sections.push_back(std::move(s));
  part_sections_.clear();
  return std::move(code_);
}

}  // namespace quadzip::chunks
