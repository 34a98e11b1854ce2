// encode(): the polygon codec (format 13, or the thesis's format 1), messy input as manifold
// pieces plus a repair section, and method delaunay2d (format 4). Each path codes its
// mandatory sections itself, then write_stream() adds the optional ones (optional_sections.h)
// for the mesh as the decoder will order it.
#include <algorithm>
#include <atomic>
#include <optional>
#include <string>

#include "connectivity/edge_table.h"
#include "connectivity/face_list.h"
#include "connectivity/thesis_encoder.h"
#include "connectivity/forward_codec.h"
#include "connectivity/thesis_stream.h"
#include "core/byte_io.h"
#include "core/face_match.h"
#include "core/status.h"
#include "geometry/geometry_codec.h"
#include "geometry/topology.h"
#include "planar/planar_codec.h"
#include "quadzip/quadzip.h"
#include "repair/make_manifold.h"
#include "repair/splits.h"
#include "stream/container.h"
#include "stream/messy_testing.h"
#include "stream/optional_sections.h"
#include "stream/polygon_encoder.h"

namespace quadzip {

namespace {
std::atomic<stream::MessyCoding> g_messy_coding{stream::MessyCoding::kSmaller};
}  // namespace

void stream::choose_messy_coding_for_testing(stream::MessyCoding coding) { g_messy_coding = coding; }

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

// The mandatory sections, then the optional sections of `mesh` as decoded in this order.
// Sets the report's orders, total size and optional-section fields; the caller the rest.
// minor: what the mandatory sections need (0: nothing beyond x.0).
std::vector<uint8_t> write_stream(const Mesh& mesh, const EncodeOptions& options, uint32_t major,
                                  std::vector<Section> sections, std::vector<uint32_t> vertex_order,
                                  std::vector<std::pair<uint32_t, uint32_t>> face_order,
                                  std::span<const float> decoded_positions, EncodeReport* report, uint32_t minor = 0) {
  const stream::EncodedSections optional =
      stream::encode_optional_sections(mesh, vertex_order, face_order, decoded_positions, options, report);
  optional.add_to(sections);
  std::vector<uint8_t> out = write_container(sections, major, std::max(minor, optional.minor));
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

void report_polygon(const stream::PolygonCode& code, const std::vector<uint8_t>& out, EncodeReport* report) {
  if (!report) return;
  report->bytes_connectivity = code.bytes_connectivity;
  report->bytes_geometry = code.bytes_geometry;
  report->bytes_container = out.size() - code.bytes_connectivity - code.bytes_geometry - report->bytes_attributes;
  report->parts = code.parts;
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
  stream::PolygonParams params;
  params.want_cost = report != nullptr;
  params.want_positions = stream::needs_decoded_positions(mesh);
  QZ_TRY_ASSIGN(code, stream::code_mesh(mesh, options, params));
  if (code.fallback.empty()) code.fallback = std::move(fallback);  // why delaunay2d was not written
  if (report) *report = EncodeReport{};
  std::vector<uint8_t> out =
      write_stream(mesh, options, code.format, code.views(), std::move(code.order.vertex_order),
                   std::move(code.order.face_order), code.decoded_positions, report, code.minor);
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
  std::vector<uint8_t> copies(pieces.mesh.vertex_count(), 0);  // decoded positions dropped: merged back
  std::fill(copies.begin() + nv, copies.end(), uint8_t{1});
  stream::PolygonParams params;
  params.want_cost = report != nullptr;
  params.want_positions = want_positions;
  params.droppable = copies;
  QZ_TRY_ASSIGN(code, stream::code_mesh(pieces.mesh, options, params));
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
  std::vector<uint32_t> decoded_face(pieces.repeats.empty() ? 0 : mesh.face_count(), 0xffffffffu);
  for (uint32_t i = 0; i < code.order.face_order.size(); ++i) {
    const auto [piece_face, rot] = code.order.face_order[i];
    const uint32_t f = pieces.input_face[piece_face], deg = mesh.face_degree(f);
    if (pieces.flipped[piece_face]) edits.flips.push_back(i);
    face_order.push_back({f, pieces.flipped[piece_face] ? (deg - rot) % deg : rot});
    if (!decoded_face.empty()) decoded_face[f] = i;
  }
  // Input face f appended as it is (a stored face of the repair section).
  auto store = [&](uint32_t f) {
    for (uint32_t v : mesh.face(f)) edits.extra_corners.push_back(final_id[rank[v]]);
    edits.extra_offsets.push_back(uint32_t(edits.extra_corners.size()));
    face_order.push_back({f, 0});
  };
  for (uint32_t f : pieces.kept_out) store(f);
  // Repeated faces, by the decoded face they repeat: decoded face i is input face g from its
  // corner rot (face_order), so the repeat's rotation and turn are found on input ids.
  std::vector<std::pair<repair::RepeatedFace, uint32_t>> repeats;  // (edit, input face)
  for (auto [r, g] : pieces.repeats) {
    const uint32_t i = decoded_face[g];
    const auto m = core::match_face(mesh.face(r), mesh.face(g), face_order[i].second);
    if (!m) return make_error(Error::kInvalidArgument, "internal: a repeated face does not repeat its face");
    repeats.push_back({repair::RepeatedFace{i, m->rotation, m->turned}, r});
  }
  std::stable_sort(repeats.begin(), repeats.end(), [](const auto& x, const auto& y) { return x.first.face < y.first.face; });
  // At most 64 repeats per decoded face (FORMAT.md 10, the decoder's bound on what a few bytes
  // may ask for): beyond that (a file of one triangle 20,000 times) they are stored faces.
  const size_t most_repeats = 64 * code.order.face_order.size();
  if (repeats.size() > most_repeats) {
    for (size_t i = most_repeats; i < repeats.size(); ++i) store(repeats[i].second);
    repeats.resize(most_repeats);
  }
  for (const auto& [edit, r] : repeats) edits.repeats.push_back(edit), face_order.push_back({r, 0});
  const std::vector<uint8_t> repair_bytes =
      repair::write_edits(edits, uint32_t(code.order.face_order.size()), uint32_t(order.size()));
  if (report) *report = EncodeReport{};
  std::vector<Section> sections = code.views();
  sections.push_back({uint8_t(SectionId::kRepair), repair_bytes});
  std::vector<uint8_t> out = write_stream(mesh, options, kFormatMajor, std::move(sections), std::move(vertex_order),
                                          std::move(face_order), positions, report, code.minor);
  report_polygon(code, out, report);
  if (report) {
    report->repaired = true;
    report->repair_merges = edits.merges.size(), report->repair_flips = edits.flips.size();
    report->repair_stored_faces = edits.extra_offsets.size() - 1, report->repair_detached_faces = pieces.detached_faces;
    report->repair_repeated_faces = edits.repeats.size();
    report->repair_reason = why.message;
    report->repair_face = why.face;
  }
  return out;
}

// Split vertices (repair/splits.h): the welded mesh coded as any mesh is (clean, repaired or
// as a face list; it has no repeated positions, so no second weld), then the section that gives
// each corner its copy back; the optional sections on the input mesh.
Result<std::vector<uint8_t>> encode_any(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report,
                                        bool may_weld);

Result<std::vector<uint8_t>> encode_welded(const Mesh& mesh, const repair::Welded& welded, const EncodeOptions& options,
                                           EncodeReport* report) {
  EncodeReport inner;
  QZ_TRY_ASSIGN(bytes, encode_any(welded.mesh, options, &inner, false));
  if (inner.format != kFormatMajor) return make_error(Error::kInvalidArgument, "the welded mesh needs the thesis's stream");
  QZ_TRY_ASSIGN(container, read_container(bytes));
  std::vector<uint32_t> final_order;
  const conn::ConquestOrder order{inner.vertex_order, inner.face_order};
  const std::vector<uint8_t> splits = repair::write_splits(mesh, welded, order, final_order);
  std::vector<float> positions;  // the split mesh's decoded positions, if the optional sections need them
  if (stream::needs_decoded_positions(mesh)) {
    QZ_TRY_ASSIGN(decoded, decode(bytes));
    std::vector<uint32_t> rank(welded.mesh.vertex_count());
    for (uint32_t d = 0; d < inner.vertex_order.size(); ++d) rank[inner.vertex_order[d]] = d;
    positions.reserve(3 * final_order.size());
    for (uint32_t u : final_order) {
      const uint32_t d = rank[welded.welded_of[u]];
      positions.insert(positions.end(), decoded.positions.begin() + 3 * size_t{d},
                       decoded.positions.begin() + 3 * size_t{d} + 3);
    }
  }
  std::vector<Section> sections = container.sections;
  sections.push_back({uint8_t(SectionId::kSplits), splits});
  std::vector<uint32_t> vertex_order = std::move(final_order);
  std::vector<std::pair<uint32_t, uint32_t>> face_order = std::move(inner.face_order);
  EncodeReport outer = inner;
  std::vector<uint8_t> out = write_stream(mesh, options, kFormatMajor, std::move(sections), std::move(vertex_order),
                                          std::move(face_order), positions, &outer, container.minor);
  if (report) {
    *report = std::move(outer);
    report->bytes_container = out.size() - report->bytes_connectivity - report->bytes_geometry - report->bytes_attributes;
    report->split_copies = mesh.vertex_count() - welded.mesh.vertex_count();
  }
  return out;
}

// A soup: the faces as they are in a face list (connectivity/face_list.h), the positions in the
// input's order predicted over those faces. Vertex and face order are the input's.
Result<std::vector<uint8_t>> encode_face_list(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report,
                                              const Status& why) {
  if (mesh.vertex_count() > 0x7fffffffu) return make_error(Error::kTooLarge, "too many vertices for a face list");
  const std::vector<uint8_t> faces = conn::encode_face_list(mesh);
  const uint32_t nv = uint32_t(mesh.vertex_count());
  std::vector<uint32_t> offsets = mesh.face_offsets;
  if (offsets.empty()) offsets.push_back(0);
  geom::Topology topo(nv, mesh.face_indices, offsets);
  geom::GeometryChoice choice;
  std::vector<float> positions = mesh.positions;
  const std::vector<uint8_t> g = geom::encode_geometry_in_place(positions, topo, options.quantization_bits, &choice, {},
                                                                stream::residual_tables_for(options, nv));
  std::vector<float> decoded;
  if (options.quantization_bits && stream::needs_decoded_positions(mesh)) {
    geom::grid_to_decoded_positions(positions, g);
    decoded = std::move(positions);
  } else if (stream::needs_decoded_positions(mesh)) {
    decoded = mesh.positions;
  }
  std::vector<uint32_t> vertex_order(nv);
  for (uint32_t i = 0; i < nv; ++i) vertex_order[i] = i;
  std::vector<std::pair<uint32_t, uint32_t>> face_order(mesh.face_count());
  for (uint32_t f = 0; f < face_order.size(); ++f) face_order[f] = {f, 0};
  if (report) *report = EncodeReport{};
  std::vector<uint8_t> out =
      write_stream(mesh, options, kFormatMajor, {{uint8_t(SectionId::kFaceList), faces}, {uint8_t(SectionId::kGeometry), g}},
                   std::move(vertex_order), std::move(face_order), decoded, report, geom::minor_needed(choice));
  if (report) {
    report->bytes_connectivity = faces.size();
    report->bytes_geometry = g.size();
    report->bytes_container = out.size() - faces.size() - g.size() - report->bytes_attributes;
    report->geometry_mode = uint32_t(choice.mode);
    report->decimals = choice.decimals;
    report->max_error = choice.max_error;
    report->face_list = true;
    report->repair_reason = why.message;
    report->repair_face = why.face;
  }
  return out;
}

Result<std::vector<uint8_t>> encode_any(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report,
                                        bool may_weld) {
  if (auto s = check_mesh_arrays(mesh)) return *s;
  if (auto s = stream::check_quantizable_positions(mesh.positions, options)) return *s;
  if (auto s = stream::check_optional_sections(mesh, options)) return *s;
  if (options.method == Method::kDelaunay2D) {
    auto planar = encode_delaunay2d(mesh, options, report);
    if (planar.ok() || planar.status().code != Error::kTooLarge || !options.allow_fallback) return planar;
    EncodeOptions polygon = options;
    polygon.method = Method::kPolygon;
    polygon.format = kFormatMajor;
    return encode_polygon(mesh, polygon, report, planar.status().message);
  }
  // A mesh whose vertices repeat positions (a vertex per face or seam) may code smaller
  // welded: both are coded, the smaller kept.
  std::optional<Result<std::vector<uint8_t>>> welded_stream;
  EncodeReport welded_report;
  if (may_weld && options.format == kFormatMajor && g_messy_coding == stream::MessyCoding::kSmaller)
    if (auto welded = repair::weld(mesh))
      welded_stream = encode_welded(mesh, *welded, options, report ? &welded_report : nullptr);
  auto smaller = [&](Result<std::vector<uint8_t>> r) -> Result<std::vector<uint8_t>> {
    if (welded_stream && welded_stream->ok() && (!r.ok() || welded_stream->value().size() < r.value().size())) {
      if (report) *report = std::move(welded_report);
      return std::move(*welded_stream);
    }
    return r;
  };
  auto strict = encode_polygon(mesh, options, report, {});
  const Error code = strict.ok() ? Error::kCorrupt : strict.status().code;
  const bool messy = code == Error::kNonManifoldEdge || code == Error::kInconsistentOrientation ||
                     code == Error::kNonManifoldVertex || code == Error::kDegenerateFace;
  if (strict.ok() || !messy || !options.repair) return strict.ok() ? smaller(std::move(strict)) : strict;
  if (options.format == kThesisFormat) {
    Status s = strict.status();
    s.message += " (format 1 takes clean manifolds only; the default format " + std::to_string(kFormatMajor) +
                 " codes such input exactly)";
    return s;
  }
  // Messy: manifold pieces plus edits, or the faces as they are where that is smaller (soups).
  const stream::MessyCoding forced = g_messy_coding;
  if (forced == stream::MessyCoding::kRepair) return encode_repaired(mesh, options, report, strict.status());
  if (forced == stream::MessyCoding::kFaceList) return encode_face_list(mesh, options, report, strict.status());
  EncodeReport list_report;
  auto list = encode_face_list(mesh, options, report ? &list_report : nullptr, strict.status());
  auto repaired = encode_repaired(mesh, options, report, strict.status());
  if (list.ok() && (!repaired.ok() || list.value().size() < repaired.value().size())) {
    if (report) *report = std::move(list_report);
    return smaller(std::move(list));
  }
  return smaller(std::move(repaired));
}

}  // namespace

Result<std::vector<uint8_t>> encode(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report) {
  return encode_any(mesh, options, report, true);
}

}  // namespace quadzip
