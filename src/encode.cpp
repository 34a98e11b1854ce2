// encode(): the polygon codec (format 8, or the thesis's format 1), messy input as manifold
// pieces plus a repair section, and method delaunay2d (format 4). Each path codes its
// mandatory sections itself, then write_stream() adds the optional ones (optional_sections.h)
// for the mesh as the decoder will order it.
#include <optional>
#include <string>

#include "connectivity/edge_table.h"
#include "connectivity/thesis_encoder.h"
#include "connectivity/forward_codec.h"
#include "connectivity/thesis_stream.h"
#include "core/byte_io.h"
#include "core/status.h"
#include "geometry/geometry_codec.h"
#include "geometry/topology.h"
#include "planar/planar_codec.h"
#include "quadzip/quadzip.h"
#include "repair/make_manifold.h"
#include "stream/container.h"
#include "stream/optional_sections.h"

namespace quadzip {
namespace {

std::optional<Status> check_mesh_arrays(const Mesh& m) {
  if (m.positions.size() % 3) return make_error(Error::kInvalidArgument, "positions not xyz");
  if (!m.face_offsets.empty() &&
      (m.face_offsets.front() != 0 || m.face_offsets.back() != m.face_indices.size()))
    return make_error(Error::kInvalidArgument, "face_offsets do not cover face_indices");
  for (size_t f = 0; f + 1 < m.face_offsets.size(); ++f)
    if (m.face_offsets[f + 1] < m.face_offsets[f])
      return make_error(Error::kInvalidArgument, "face_offsets decrease");
  if (m.face_offsets.empty() && !m.face_indices.empty())
    return make_error(Error::kInvalidArgument, "face_indices without face_offsets");
  return std::nullopt;
}

// Input positions in the decoder's vertex order (lossless geometry decodes to exactly these).
std::vector<float> positions_in_order(const Mesh& mesh, std::span<const uint32_t> vertex_order) {
  std::vector<float> p(3 * vertex_order.size());
  for (size_t i = 0; i < vertex_order.size(); ++i)
    for (int a = 0; a < 3; ++a) p[3 * i + a] = mesh.positions[3 * size_t{vertex_order[i]} + a];
  return p;
}

// The mandatory sections, then the optional sections of `mesh` as decoded in this order.
// Sets the report's orders, total size and optional-section fields; the caller the rest.
std::vector<uint8_t> write_stream(const Mesh& mesh, const EncodeOptions& options, uint32_t major,
                                  std::vector<Section> sections, std::vector<uint32_t> vertex_order,
                                  std::vector<std::pair<uint32_t, uint32_t>> face_order,
                                  std::span<const float> decoded_positions, EncodeReport* report) {
  const stream::EncodedSections optional =
      stream::encode_optional_sections(mesh, vertex_order, face_order, decoded_positions, options, report);
  optional.add_to(sections);
  std::vector<uint8_t> out = write_container(sections, major, optional.minor);
  if (report) {
    report->vertex_order = std::move(vertex_order);
    report->face_order = std::move(face_order);
    report->bytes_total = out.size();
    report->format = major;
  }
  return out;
}

Result<std::vector<uint8_t>> encode_delaunay2d(const Mesh& mesh, const EncodeOptions& options,
                                               EncodeReport* report) {
  planar::PlanarReport pr;
  std::vector<float> decoded;
  QZ_TRY_ASSIGN(section, planar::encode_planar(mesh, options.quantization_bits, &pr,
                                               stream::needs_decoded_positions(mesh) ? &decoded : nullptr));
  if (report) *report = EncodeReport{};
  std::vector<uint8_t> out = write_stream(mesh, options, kDelaunay2DFormat, {{uint8_t(SectionId::kDelaunay2D), section}},
                                          std::move(pr.vertex_order), std::move(pr.face_order), decoded, report);
  if (report) {
    report->bytes_connectivity = pr.bytes_connectivity;
    report->bytes_geometry = pr.bytes_geometry;
    report->bytes_container = out.size() - section.size() - report->bytes_attributes;
    report->geometry_mode = pr.grid == planar::Grid::kQuantized ? 1 : pr.grid == planar::Grid::kDecimal ? 3 : 4;
    report->decimals = pr.decimals;
    report->max_error = pr.max_error;
    report->flips = pr.flips;
    report->rounds = pr.rounds;
  }
  return out;
}

// The mandatory sections of a polygon stream and how the decoder orders the mesh.
struct PolygonCode {
  uint32_t format = kFormatMajor;  // what was written (kThesisFormat if the forward coder could not)
  std::vector<uint8_t> connectivity, geometry;
  conn::ConquestOrder order;
  std::vector<float> decoded_positions;  // decoder order, when the optional sections need them
  geom::GeometryChoice choice;
  conn::ForwardCost cost;
  std::string fallback;  // why format 8 was not written
};

// free_from: vertices with this id or above are copies whose decoded position is dropped.
// want_cost: the connectivity's cost split (for reports). want_positions: decoded_positions.
Result<PolygonCode> code_polygon(const Mesh& mesh, const EncodeOptions& options, bool want_cost, bool want_positions,
                                 uint32_t free_from = 0xffffffffu) {
  if (options.format != kFormatMajor && options.format != kThesisFormat)
    return make_error(Error::kInvalidArgument,
                      "format " + std::to_string(options.format) + " cannot be asked for (8, the default, or 1: the "
                          "thesis's stream; 4 is Method::kDelaunay2D)");
  if (options.quantization_bits > 30)
    return make_error(Error::kInvalidArgument, "quantization bits must be 1..30 (0: lossless)");
  if (options.quantization_bits && options.format == kThesisFormat)
    return make_error(Error::kInvalidArgument, "quantization needs format 8 (format 1 stores raw float32 positions)");
  // The table reads the mesh's index array in place where it can (the mesh outlives it).
  QZ_TRY_ASSIGN(table, conn::build_edge_table(mesh, /*borrow=*/true));
  if (table.polygon_count() && options.format == kThesisFormat) {
    const uint32_t f = table.input_face(conn::FaceId(table.quad_count()));
    Status s = make_error(Error::kNotQuad, "face " + std::to_string(f + 1) + " has " +
                                               std::to_string(mesh.face_degree(f)) +
                                               " corners; format 1 codes quads only (use the default format 8)");
    s.face = f;
    return s;
  }
  PolygonCode code;
  code.format = options.format;
  if (code.format == kFormatMajor) {
    auto forward = conn::encode_forward_connectivity(table, &code.order, want_cost ? &code.cost : nullptr);
    if (forward.ok()) {
      code.connectivity = std::move(forward).value();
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
    code.connectivity = std::move(thesis.buffer());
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
    // On large meshes the predictor's corner lists only (a pass with mirror copies rebuilds it
    // with all).
    geom::Topology topo(nv, corners, offsets, geom::corner_lists_for_size(corners.size()));
    std::vector<uint8_t> free(nv, 0);
    bool any_free = false;
    for (uint32_t i = 0; i < free.size(); ++i) any_free |= (free[i] = order.vertex_order[i] >= free_from) != 0;
    // Static residual tables where their bytes are negligible and their fixed frequencies fit
    // (docs/ALGORITHM.md 14).
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
    constexpr uint32_t kTablesFrom = 0;  // fuzzing puts the two-way pass under every input
#else
    constexpr uint32_t kTablesFrom = 65536;
#endif
    geom::TableUse tables = geom::TableUse::kNo;
    if (options.residual_coding == ResidualCoding::kTables) tables = geom::TableUse::kYes;
    if (options.residual_coding == ResidualCoding::kAuto && nv >= kTablesFrom) tables = geom::TableUse::kUnlessLarger;
    // Quantized, the positions are not needed afterwards: the last coding turns them into
    // grid values in place.
    const uint32_t bits = options.quantization_bits;
    std::vector<uint8_t> g = any_free ? geom::encode_geometry(positions, topo, bits, &code.choice, {}, tables)
                                      : geom::encode_geometry_in_place(positions, topo, bits, &code.choice, {}, tables);
    if (any_free) {
      // Copies at their predictions cost nothing themselves but may predict their neighbours
      // worse than their true positions would: keep the smaller.
      geom::GeometryChoice c;
      std::vector<uint8_t> h = geom::encode_geometry_in_place(positions, topo, bits, &c, free, tables);
      if (h.size() < g.size()) g = std::move(h), code.choice = c;
    }
    // Quantized, `positions` hold every vertex's grid value now (copies too: their decoded
    // values are dropped), which the section's header turns into the decoded positions.
    if (bits && want_positions) geom::grid_to_decoded_positions(positions, g);
    if (bits && !want_positions) positions.clear();
    geom.bytes(g);
  }
  code.geometry = std::move(geom.buffer());
  if (want_positions) code.decoded_positions = std::move(positions);
  return code;
}

void report_polygon(const PolygonCode& code, const std::vector<uint8_t>& out, EncodeReport* report) {
  if (!report) return;
  report->bytes_connectivity = code.connectivity.size();
  report->bytes_geometry = code.geometry.size();
  report->bytes_container = out.size() - code.connectivity.size() - code.geometry.size() - report->bytes_attributes;
  report->fallback_reason = code.fallback;
  report->geometry_mode = uint32_t(code.choice.mode);
  report->decimals = code.choice.decimals;
  report->max_error = code.choice.max_error;
  if (code.format != kThesisFormat) {
    report->bytes_opcodes = code.cost.opcodes, report->bytes_holes = code.cost.holes;
    report->bytes_aux = code.cost.aux;
    report->bytes_headers = double(report->bytes_connectivity) - code.cost.opcodes - code.cost.holes - code.cost.aux;
  }
}

Result<std::vector<uint8_t>> encode_polygon(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report,
                                            std::string fallback) {
  QZ_TRY_ASSIGN(code, code_polygon(mesh, options, report != nullptr, stream::needs_decoded_positions(mesh)));
  if (code.fallback.empty()) code.fallback = std::move(fallback);  // why delaunay2d was not written
  if (report) *report = EncodeReport{};
  std::vector<uint8_t> out = write_stream(
      mesh, options, code.format,
      {{uint8_t(SectionId::kConnectivity), code.connectivity}, {uint8_t(SectionId::kGeometry), code.geometry}},
      std::move(code.order.vertex_order), std::move(code.order.face_order), code.decoded_positions, report);
  report_polygon(code, out, report);
  return out;
}

// Messy input: the manifold pieces coded as usual, then the edits that restore the input, then
// the optional sections on the restored mesh.
Result<std::vector<uint8_t>> encode_repaired(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report,
                                             const Status& why) {
  QZ_TRY_ASSIGN(pieces, repair::make_manifold(mesh));
  const uint32_t nv = uint32_t(mesh.vertex_count());
  const bool want_positions = stream::needs_decoded_positions(mesh);
  QZ_TRY_ASSIGN(code, code_polygon(pieces.mesh, options, report != nullptr, want_positions, nv));
  if (code.format != kFormatMajor)  // the pieces are manifold, and the thesis's stream has no repair section
    return make_error(Error::kInvalidArgument, "this mesh's pieces cannot be coded: " + code.fallback);
  // Decoder terms: decoded piece vertex d is piece vertex order[d]; copies (ids >= nv) merge
  // into the decoded id of their input vertex, which keeps its own id.
  const std::vector<uint32_t>& order = code.order.vertex_order;
  std::vector<uint32_t> rank(order.size()), final_id(order.size(), 0), vertex_order;
  for (uint32_t d = 0; d < order.size(); ++d) rank[order[d]] = d;
  repair::Edits edits;
  std::vector<float> positions;  // the restored mesh's decoded positions, if needed
  for (uint32_t d = 0; d < order.size(); ++d) {
    if (order[d] >= nv) {
      edits.merges.push_back({d, rank[pieces.original[order[d]]]});
    } else {
      final_id[d] = uint32_t(vertex_order.size());
      vertex_order.push_back(order[d]);
      if (want_positions)
        positions.insert(positions.end(), code.decoded_positions.begin() + 3 * size_t{d},
                         code.decoded_positions.begin() + 3 * size_t{d} + 3);
    }
  }
  std::vector<std::pair<uint32_t, uint32_t>> face_order;
  face_order.reserve(mesh.face_count());
  for (uint32_t i = 0; i < code.order.face_order.size(); ++i) {
    const auto [piece_face, rot] = code.order.face_order[i];
    const uint32_t f = pieces.input_face[piece_face], deg = mesh.face_degree(f);
    if (pieces.flipped[piece_face]) edits.flips.push_back(i);
    face_order.push_back({f, pieces.flipped[piece_face] ? (deg - rot) % deg : rot});
  }
  for (uint32_t f : pieces.kept_out) {
    for (uint32_t v : mesh.face(f)) edits.extra_corners.push_back(final_id[rank[v]]);
    edits.extra_offsets.push_back(uint32_t(edits.extra_corners.size()));
    face_order.push_back({f, 0});
  }
  const std::vector<uint8_t> repair_bytes = repair::write_edits(edits);
  if (report) *report = EncodeReport{};
  std::vector<uint8_t> out = write_stream(mesh, options, kFormatMajor,
                                          {{uint8_t(SectionId::kConnectivity), code.connectivity},
                                           {uint8_t(SectionId::kGeometry), code.geometry},
                                           {uint8_t(SectionId::kRepair), repair_bytes}},
                                          std::move(vertex_order), std::move(face_order), positions, report);
  report_polygon(code, out, report);
  if (report) {
    report->repaired = true;
    report->repair_merges = edits.merges.size(), report->repair_flips = edits.flips.size();
    report->repair_stored_faces = pieces.kept_out.size(), report->repair_detached_faces = pieces.detached_faces;
    report->repair_reason = why.message;
    report->repair_face = why.face;
  }
  return out;
}

}  // namespace

Result<std::vector<uint8_t>> encode(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report) {
  if (auto s = check_mesh_arrays(mesh)) return *s;
  if (auto s = stream::check_optional_sections(mesh, options)) return *s;
  if (options.method == Method::kDelaunay2D) {
    auto planar = encode_delaunay2d(mesh, options, report);
    if (planar.ok() || planar.status().code != Error::kTooLarge || !options.allow_fallback) return planar;
    EncodeOptions polygon = options;
    polygon.method = Method::kPolygon;
    polygon.format = kFormatMajor;
    return encode_polygon(mesh, polygon, report, planar.status().message);
  }
  auto strict = encode_polygon(mesh, options, report, {});
  const Error code = strict.ok() ? Error::kCorrupt : strict.status().code;
  const bool messy = code == Error::kNonManifoldEdge || code == Error::kInconsistentOrientation ||
                     code == Error::kNonManifoldVertex || code == Error::kDegenerateFace;
  if (strict.ok() || !messy || !options.repair) return strict;
  if (options.format == kThesisFormat) {
    Status s = strict.status();
    s.message += " (format 1 takes clean manifolds only; the default format 8 codes such input exactly)";
    return s;
  }
  return encode_repaired(mesh, options, report, strict.status());
}

}  // namespace quadzip
