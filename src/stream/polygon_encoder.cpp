#include "stream/polygon_encoder.h"

#include "geometry/traversal.h"
#include "stream/position_order_testing.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <optional>

#include "chunks/chunked_encoder.h"
#include "chunks/chunked_testing.h"
#include "connectivity/edge_table.h"
#include "connectivity/thesis_stream.h"
#include "core/byte_io.h"
#include "core/status.h"
#include "geometry/anchors.h"
#include "geometry/topology.h"
#include "geometry/traversal.h"

namespace quadzip::stream {
namespace {

// Input positions in the decoder's vertex order (lossless geometry decodes to exactly these).
std::vector<float> positions_in_order(const Mesh& mesh, std::span<const uint32_t> vertex_order) {
  std::vector<float> p(3 * vertex_order.size());
  for (size_t i = 0; i < vertex_order.size(); ++i)
    for (int a = 0; a < 3; ++a) p[3 * i + a] = mesh.positions[3 * size_t{vertex_order[i]} + a];
  return p;
}

}  // namespace

std::optional<Status> check_quantizable_positions(std::span<const float> positions, const EncodeOptions& options) {
  if (!options.quantization_bits) return std::nullopt;
  for (size_t i = 0; i < positions.size(); ++i)
    if (!std::isfinite(positions[i])) {
      Status s = make_error(Error::kInvalidArgument, "vertex " + std::to_string(i / 3 + 1) + " has a coordinate " +
                                                         (std::isnan(positions[i]) ? "nan" : "inf") +
                                                         ", which cannot be quantized");
      s.hint = "compress it losslessly (no quantization), which keeps every value bit for bit";
      return s;
    }
  return std::nullopt;
}

geom::TableUse residual_tables_for(const EncodeOptions& options, uint64_t vertex_count) {
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  constexpr uint64_t kTablesFrom = 0;  // fuzzing puts the two-way pass under every input
#else
  constexpr uint64_t kTablesFrom = 65536;
#endif
  if (options.residual_coding == ResidualCoding::kTables) return geom::TableUse::kYes;
  if (options.residual_coding == ResidualCoding::kAuto && vertex_count >= kTablesFrom) return geom::TableUse::kUnlessLarger;
  return geom::TableUse::kNo;
}

std::vector<Section> PolygonCode::views() const {
  std::vector<Section> v;
  v.reserve(sections.size());
  for (const OwnedSection& s : sections) v.push_back({uint8_t(s.id), s.bytes});
  return v;
}

namespace {
std::atomic<bool> g_keep_parts{false};
std::atomic<PositionOrder> g_position_order{PositionOrder::kSmaller};
}  // namespace

void choose_position_order_for_testing(PositionOrder order) { g_position_order = order; }

Result<PolygonCode> code_polygon(const Mesh& mesh, const EncodeOptions& options, const PolygonParams& params) {
  if (options.format != kFormatMajor && options.format != kThesisFormat)
    return make_error(Error::kInvalidArgument,
                      "format " + std::to_string(options.format) + " cannot be asked for (8, the default, or 1: the "
                          "thesis's stream; 4 is Method::kDelaunay2D)");
  if (options.quantization_bits > 30)
    return make_error(Error::kInvalidArgument, "quantization bits must be 1..30 (0: lossless)");
  if (options.quantization_bits && options.format == kThesisFormat)
    return make_error(Error::kInvalidArgument, "quantization needs format " + std::to_string(kFormatMajor) +
                                                   " (format 1 stores raw float32 positions)");
  // The table reads the mesh's index array in place where it can (the mesh outlives it).
  QZ_TRY_ASSIGN(table, conn::build_edge_table(mesh, /*borrow=*/true));
  if (table.polygon_count() && options.format == kThesisFormat) {
    const uint32_t f = table.input_face(conn::FaceId(table.quad_count()));
    Status s = make_error(Error::kNotQuad, "face " + std::to_string(f + 1) + " has " +
                                               std::to_string(mesh.face_degree(f)) +
                                               " corners; format 1 codes quads only (use the default format " +
                                               std::to_string(kFormatMajor) + ")");
    s.face = f;
    return s;
  }
  PolygonCode code;
  code.format = options.format;
  std::vector<uint8_t> connectivity;
  if (code.format == kFormatMajor) {
    auto forward = conn::encode_forward_connectivity(table, &code.order, params.want_cost ? &code.cost : nullptr);
    if (forward.ok()) {
      connectivity = std::move(forward).value();
    } else if (options.quantization_bits || table.polygon_count()) {
      return make_error(Error::kInvalidArgument,
                        "this mesh cannot be coded by format " + std::to_string(code.format) + ": " +
                            forward.status().message);
    } else {
      code.fallback = forward.status().message;  // the forward hypothesis failed: keep the thesis stream
      code.format = kThesisFormat;
    }
  }
  if (code.format == kThesisFormat) {
    core::ByteWriter thesis;
    conn::write_thesis_stream(conn::encode_thesis_connectivity(table, &code.order), thesis);
    connectivity = std::move(thesis.buffer());
  }
  // The Edge Table is done with; the geometry below is the encoder's memory peak without it.
  const bool has_polygons = table.polygon_count() > 0;
  table = conn::EdgeTable();
  const conn::ConquestOrder& order = code.order;
  std::vector<float> positions = positions_in_order(mesh, order.vertex_order);
  core::ByteWriter geom;
  if (code.format == kThesisFormat) {
    geom.reserve(4 * positions.size());
    for (float x : positions) geom.f32(x);
  } else {
    // The decoder's topology: faces in conquest order over decoder vertex ids.
    std::vector<uint32_t> corners, offsets;
    const uint32_t nv = uint32_t(order.vertex_order.size());
    {
      std::vector<uint32_t> rank(nv);
      for (uint32_t i = 0; i < nv; ++i) rank[order.vertex_order[i]] = i;
      corners.reserve(mesh.face_indices.size());
      if (has_polygons) offsets.reserve(mesh.face_count() + 1), offsets.push_back(0);
      for (auto [of, rot] : order.face_order) {
        auto c = mesh.face(of);
        for (size_t i = 0; i < c.size(); ++i) corners.push_back(rank[c[(rot + i) % c.size()]]);
        if (has_polygons) offsets.push_back(uint32_t(corners.size()));
      }
    }
    geom::TableUse tables = residual_tables_for(options, nv);
    if (params.tables) tables = *params.tables;
    const uint32_t bits = options.quantization_bits;
    // Triangle meshes: every half-edge's twin, as the decoder gets them from its connectivity.
    std::vector<uint32_t> traversal, twins;
    if (geom::uses_traversal_order(offsets)) twins = geom::find_twins(nv, corners);
    // One coding of the positions `pos` (in the order of `vertex_at`: decoder ids, or the
    // traversal's) over `cs`, the corners relabelled to match. Quantized, `pos` become grid
    // values in place (copies too: their decoded values are dropped), which the section's
    // header turns into the decoded positions.
    struct Coded {
      std::vector<uint8_t> bytes;
      geom::GeometryChoice choice;
      std::vector<float> positions;  // decoded, in coding order, if asked for
      std::vector<uint32_t> isolated_order;  // the isolated vertices' new order, if anchored
    };
    auto code_positions = [&](std::vector<float> pos, std::span<const uint32_t> cs, std::span<const uint32_t> vertex_at) {
      // On large meshes the predictor's corner lists only (a pass with mirror copies rebuilds
      // it with all).
      geom::Topology topo(nv, cs, offsets, geom::corner_lists_for_size(cs.size()));
      topo.set_twins(twins);  // relabelling keeps the corners where they are
      std::vector<uint8_t> free;
      bool any_free = false;
      if (!params.droppable.empty()) {
        free.resize(nv);
        for (uint32_t i = 0; i < nv; ++i)
          any_free |= (free[i] = params.droppable[order.vertex_order[vertex_at.empty() ? i : vertex_at[i]]]) != 0;
      }
      Coded out;
      // Isolated vertices (last in either order) in the order of their anchors, which then
      // predict them (geometry/anchors.h), where that pays.
      geom::Anchoring anchoring = geom::anchor_isolated(pos, topo.referenced_count());
      if (!anchoring.order.empty()) {
        const size_t first = 3 * size_t{topo.referenced_count()};
        const std::vector<float> tail(pos.begin() + long(first), pos.end());
        for (size_t j = 0; j < anchoring.order.size(); ++j)
          std::copy_n(tail.begin() + 3 * long(anchoring.order[j]), 3, pos.begin() + long(first + 3 * j));
        if (!free.empty()) {
          const std::vector<uint8_t> free_tail(free.begin() + long(first / 3), free.end());
          for (size_t j = 0; j < anchoring.order.size(); ++j) free[first / 3 + j] = free_tail[anchoring.order[j]];
        }
        topo.set_anchors(anchoring.anchors);
        out.isolated_order = std::move(anchoring.order);
      }
      if (any_free) {
        out.bytes = geom::encode_geometry(pos, topo, bits, &out.choice, {}, tables, params.box);
        // Copies at their predictions cost nothing themselves but may predict their
        // neighbours worse than their true positions would: keep the smaller.
        geom::GeometryChoice c;
        std::vector<uint8_t> h = geom::encode_geometry_in_place(pos, topo, bits, &c, free, tables, params.box);
        if (h.size() < out.bytes.size()) out.bytes = std::move(h), out.choice = c;
      } else {
        out.bytes = geom::encode_geometry_in_place(pos, topo, bits, &out.choice, {}, tables, params.box);
      }
      if (bits && params.want_positions) geom::grid_to_decoded_positions(pos, out.bytes);
      if (params.want_positions) out.positions = std::move(pos);
      return out;
    };
    // Triangle meshes are coded in the conquest's order and in the traversal's
    // (geometry/traversal.h), and the smaller kept: the traversal gives more vertices several
    // parallelograms (scans 1-15 % smaller), the conquest's order suits very regular
    // tessellations (trimesh's capsule: the traversal 12 % larger).
    std::optional<Coded> in_traversal;
    const PositionOrder forced = g_position_order;
    if (geom::uses_traversal_order(offsets) && forced != PositionOrder::kConquest) {
      traversal = geom::prediction_degree_order(nv, corners, twins);
      std::vector<uint32_t> rank(nv), relabelled(corners.size());
      for (uint32_t i = 0; i < nv; ++i) rank[traversal[i]] = i;
      for (size_t i = 0; i < corners.size(); ++i) relabelled[i] = rank[corners[i]];
      std::vector<float> pos;
      geom::positions_to_order(positions, traversal, pos);
      in_traversal = code_positions(std::move(pos), relabelled, traversal);
    }
    Coded best = code_positions(std::move(positions), corners, {});
    positions.clear();
    if (in_traversal && (in_traversal->bytes.size() < best.bytes.size() || forced == PositionOrder::kTraversal)) {
      best = std::move(*in_traversal);
      geom::mark_traversal_order(best.bytes);
      if (params.want_positions) geom::positions_from_order(best.positions, traversal, positions);
    } else {
      positions = std::move(best.positions);
    }
    in_traversal.reset();
    // Isolated vertices are numbered last, in the order their anchors took (in either coding
    // order they are its tail, by decoder id).
    if (!best.isolated_order.empty()) {
      std::vector<uint32_t>& vo = code.order.vertex_order;
      const size_t first = vo.size() - best.isolated_order.size();
      const std::vector<uint32_t> tail(vo.begin() + long(first), vo.end());
      for (size_t j = 0; j < tail.size(); ++j) vo[first + j] = tail[best.isolated_order[j]];
    }
    code.choice = best.choice;
    code.minor = std::max(code.minor, geom::minor_needed(best.choice));
    std::vector<uint8_t>& g = best.bytes;
    geom.bytes(g);
  }
  code.bytes_connectivity = connectivity.size();
  code.bytes_geometry = geom.size();
  code.sections.push_back({SectionId::kConnectivity, std::move(connectivity)});
  code.sections.push_back({SectionId::kGeometry, std::move(geom.buffer())});
  if (params.want_positions) code.decoded_positions = std::move(positions);
  return code;
}



Result<PolygonCode> code_mesh(const Mesh& mesh, const EncodeOptions& options, const PolygonParams& params) {
  if (chunks::wants_parts(mesh, options)) {
    auto chunked = chunks::code_chunked(mesh, options, params);
    if (chunked.ok()) {
      // A part's fixed costs (its models learning afresh, its border coded from scratch) are
      // a few hundred bytes: on very compressible meshes (regular subdivision surfaces, under a
      // byte per face) that can be a tenth of the stream, and on a mesh of a few parts its
      // border is a large share (scans of 70k-100k triangles: +3-5 %). There the whole mesh is
      // coded too, and kept if the parts cost more than 3 % more, or 1 % for at most 8 parts,
      // whose parallel decode saves a few milliseconds (nefertiti, 4 parts: +2.7 %, and the
      // whole mesh within 0.4 % of Draco's file). (Smaller parts than 4,096 faces were asked
      // for, and cost more than that by their size.)
      const size_t bytes = chunked.value().bytes_connectivity + chunked.value().bytes_geometry;
      const bool few_parts = options.part_faces >= 4096 && mesh.face_count() <= 8 * size_t{options.part_faces};
      if ((bytes >= mesh.face_count() && !few_parts) || g_keep_parts) return chunked;
      auto whole = code_polygon(mesh, options, params);
      if (!whole.ok()) return chunked;
      const size_t whole_bytes = whole.value().bytes_connectivity + whole.value().bytes_geometry;
      return 100 * bytes > (few_parts ? 101 : 103) * whole_bytes ? std::move(whole) : std::move(chunked);
    }  // else the mesh as a whole names its problem, or codes
  }
  return code_polygon(mesh, options, params);
}

}  // namespace quadzip::stream

namespace quadzip::chunks {
void keep_parts_for_testing(bool keep) { stream::g_keep_parts = keep; }
}  // namespace quadzip::chunks
