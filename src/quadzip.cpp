// The public API: encode/decode/inspect glue between the container, the connectivity codec
// and the geometry section. Geometry in v1 is float32 positions in decoder vertex order.
#include "quadzip/quadzip.h"

#include <numeric>
#include <optional>
#include <string>

#include "attributes/corner_attributes.h"
#include "colors/vertex_colors.h"
#include "metadata/face_tags.h"
#include "repair/make_manifold.h"
#include "connectivity/decoder.h"
#include "connectivity/edge_table.h"
#include "connectivity/encoder.h"
#include "connectivity/forward_codec.h"
#include "connectivity/opcodes.h"
#include "connectivity/stream_v1.h"
#include "container.h"
#include "core/byte_io.h"
#include "core/status.h"
#include "geometry/geometry_codec.h"
#include "geometry/manifold_check.h"
#include "geometry/topology.h"
#include "planar/planar_codec.h"

namespace quadzip {

const char* version() { return QUADZIP_VERSION_STRING; }
uint32_t version_number() { return QUADZIP_VERSION_NUMBER; }

const char* error_name(Error e) {
  switch (e) {
    case Error::kInvalidArgument: return "invalid-argument";
    case Error::kNotQuad: return "not-quad";
    case Error::kDegenerateFace: return "degenerate-face";
    case Error::kBadIndex: return "bad-index";
    case Error::kNonManifoldEdge: return "non-manifold-edge";
    case Error::kInconsistentOrientation: return "inconsistent-orientation";
    case Error::kNonManifoldVertex: return "non-manifold-vertex";
    case Error::kTooLarge: return "too-large";
    case Error::kBadMagic: return "bad-magic";
    case Error::kUnsupportedVersion: return "unsupported-version";
    case Error::kTruncated: return "truncated";
    case Error::kChecksumMismatch: return "checksum-mismatch";
    case Error::kCorrupt: return "corrupt";
    case Error::kNotPlanar: return "not-planar";
  }
  return "unknown";
}

void Mesh::add_face(std::span<const uint32_t> corners) {
  if (face_offsets.empty()) face_offsets.push_back(0);
  face_indices.insert(face_indices.end(), corners.begin(), corners.end());
  face_offsets.push_back(static_cast<uint32_t>(face_indices.size()));
}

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

// A parsed stream: sections checked, connectivity not yet decoded.
struct Parsed {
  uint32_t major = 0, minor = 0;
  std::span<const uint8_t> connectivity, geometry;
  uint32_t vertex_count = 0;
  std::span<const uint8_t> attributes;  // empty if the stream has none
  std::span<const uint8_t> metadata;    // likewise
  std::span<const uint8_t> repair;      // empty unless the input was messy
  std::span<const uint8_t> colors;      // empty if none
  bool repaired = false;                 // the repair section applies
};

Result<Parsed> parse(std::span<const uint8_t> data) {
  QZ_TRY_ASSIGN(c, read_container(data));
  if (c.kind == StreamKind::kDelaunay2D) {
    if (c.sections.size() != 1 || c.sections[0].id != uint8_t(SectionId::kDelaunay2D))
      return make_error(Error::kCorrupt, "expected one delaunay2d section");
    return Parsed{c.major, c.minor, c.sections[0].bytes, {}, 0, c.find(SectionId::kAttributes), c.find(SectionId::kMetadata), {},
                  c.find(SectionId::kColors)};
  }
  // A repair section follows the geometry when the input was messy (never in the thesis's stream).
  const bool polygon = c.kind == StreamKind::kPolygon;
  const bool repaired = polygon && c.sections.size() == 3;
  if (c.sections.size() != 2u + repaired || c.sections[0].id != uint8_t(SectionId::kConnectivity) ||
      c.sections[1].id != uint8_t(SectionId::kGeometry) ||
      (repaired && c.sections[2].id != uint8_t(SectionId::kRepair)))
    return make_error(Error::kCorrupt, polygon ? "expected connectivity and geometry sections, then at most a repair section"
                                               : "expected a connectivity and a geometry section");
  Parsed p{c.major, c.minor, c.sections[0].bytes, c.sections[1].bytes, 0, c.find(SectionId::kAttributes),
           c.find(SectionId::kMetadata), repaired ? c.sections[2].bytes : std::span<const uint8_t>{},
           c.find(SectionId::kColors), repaired};
  // The vertex count leads every connectivity layout.
  core::ByteReader r(p.connectivity);
  const uint64_t nv = r.varint();
  if (!r.ok() || nv > 0xfffffffeull) return make_error(Error::kTruncated, "connectivity header truncated");
  p.vertex_count = static_cast<uint32_t>(nv);
  if (c.kind == StreamKind::kThesis && p.geometry.size() != 12ull * p.vertex_count)
    return make_error(Error::kCorrupt, "geometry section size does not match the vertex count");
  return p;
}

// Decoded faces in conquest order: corners, and face offsets unless every face is a quad.
struct Faces {
  std::vector<uint32_t> corners, offsets;
  bool forward = false;  // from the forward decoder, whose checks leave only these edges open
  std::vector<std::pair<uint32_t, uint32_t>> unverified_edges;
  size_t count() const { return offsets.empty() ? corners.size() / 4 : offsets.size() - 1; }
};

// The decoded faces must be an oriented 2-manifold with one fan per vertex
// (design/connectivity.md 8): checked in full after Wrap&Zip (format 1); after the forward
// decoder, which guarantees the rest itself, only where it created an edge between old vertices.
std::optional<std::string> check_decoded(const Faces& f, const geom::Topology& topo) {
  return f.forward ? geom::check_edges(topo, f.unverified_edges) : geom::check_manifold(topo);
}

// The decoder's topology; on large meshes with only the corner lists its final check and the
// geometry section read: the forward decoder's check needs complete lists at the first vertex
// of each listed pair, the predictor its own (topology.h); Wrap&Zip's full check and mirror
// copies need all.
geom::Topology decoder_topology(const Parsed& p, const Faces& f) {
  if (!f.forward) return geom::Topology(p.vertex_count, f.corners, f.offsets);
  geom::CornerLists lists = geom::corner_lists_for_size(f.corners.size());
  if (geom::corner_lists_for(p.geometry) == geom::CornerLists::kAll) lists = geom::CornerLists::kAll;
  std::vector<uint32_t> checked;
  if (lists == geom::CornerLists::kPredictor) {
    checked.reserve(f.unverified_edges.size());
    for (auto [a, b] : f.unverified_edges) checked.push_back(a);
  }
  return geom::Topology(p.vertex_count, f.corners, f.offsets, lists, checked);
}

Result<Faces> decode_faces(const Parsed& p, conn::ForwardCost* cost, conn::ConnectivityCode* v1_out) {
  if (p.major == kThesisFormat) {
    QZ_TRY_ASSIGN(code, conn::read_connectivity_v1(p.connectivity));
    QZ_TRY_ASSIGN(quads, conn::decode_connectivity(code));
    if (v1_out) *v1_out = std::move(code);
    return Faces{std::move(quads), {}, false, {}};
  }
  QZ_TRY_ASSIGN(d, conn::decode_forward_connectivity(p.connectivity, cost));
  return Faces{std::move(d.corners), std::move(d.offsets), true, std::move(d.unverified_edges)};
}

}  // namespace

namespace {

// The corner-attribute section for a mesh whose decoded order is known (empty if it has none).
struct AttributeResult {
  std::vector<uint8_t> bytes;
  std::vector<uint32_t> texcoord_order, normal_order;
  double texcoord_error = 0, normal_error = 0;
  attr::Quantization bits;
  uint32_t minor = 0;
  void report(EncodeReport* r) {
    if (!r) return;
    r->texcoord_order = std::move(texcoord_order), r->normal_order = std::move(normal_order);
    r->bytes_attributes = bytes.size();
    r->texcoord_max_error = texcoord_error, r->normal_max_error = normal_error;
    r->texcoord_bits = bits.texcoord_bits, r->normal_bits = bits.normal_bits;
  }
};
// decoded_positions: what the decoder will have, in its vertex order (the geometric
// attribute predictors need exactly those).
AttributeResult with_attributes(const Mesh& mesh, const EncodeOptions& options, const std::vector<uint32_t>& vertex_order,
                                const std::vector<std::pair<uint32_t, uint32_t>>& face_order,
                                std::span<const float> decoded_positions) {
  AttributeResult out;
  if (!attr::has_attributes(mesh)) return out;
  std::vector<uint32_t> rank(vertex_order.size());
  for (uint32_t i = 0; i < rank.size(); ++i) rank[vertex_order[i]] = i;
  out.bits = {options.texcoord_bits, options.normal_bits};
  out.bytes = attr::encode_attributes(mesh, {face_order, rank}, out.bits, decoded_positions, &out.minor,
                                      &out.texcoord_order, &out.normal_order, &out.texcoord_error, &out.normal_error);
  return out;
}

// The optional sections that follow the decoded mesh as a whole: OBJ metadata and vertex
// colours (each empty if the mesh has none), and the minor version they need.
struct Extras {
  std::vector<uint8_t> metadata, colors;
  uint32_t minor(uint32_t attributes_minor) const {
    return !colors.empty() ? 4 : !metadata.empty() ? 3 : attributes_minor;
  }
  void add_to(std::vector<Section>& sections) const {
    if (!metadata.empty()) sections.push_back({uint8_t(SectionId::kMetadata), metadata});
    if (!colors.empty()) sections.push_back({uint8_t(SectionId::kColors), colors});
  }
};
Extras with_extras(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                   std::span<const std::pair<uint32_t, uint32_t>> face_order) {
  Extras out;
  if (!meta::has_metadata(mesh) && mesh.colors.empty()) return out;
  std::vector<uint32_t> rank(mesh.vertex_count(), 0), corners, offsets{0};
  for (uint32_t i = 0; i < vertex_order.size(); ++i) rank[vertex_order[i]] = i;
  corners.reserve(mesh.face_indices.size());
  for (auto [f, rot] : face_order) {
    const auto c = mesh.face(f);
    for (size_t j = 0; j < c.size(); ++j) corners.push_back(rank[c[(rot + j) % c.size()]]);
    offsets.push_back(uint32_t(corners.size()));
  }
  if (meta::has_metadata(mesh)) out.metadata = meta::encode_metadata(mesh, face_order, corners, offsets);
  if (!mesh.colors.empty()) out.colors = color::encode_colors(mesh, vertex_order, corners, offsets);
  return out;
}

// Input positions in the decoder's vertex order (lossless geometry decodes to exactly these).
std::vector<float> positions_in_order(const Mesh& mesh, std::span<const uint32_t> vertex_order) {
  std::vector<float> p(3 * vertex_order.size());
  for (size_t i = 0; i < vertex_order.size(); ++i)
    for (int a = 0; a < 3; ++a) p[3 * i + a] = mesh.positions[3 * size_t{vertex_order[i]} + a];
  return p;
}

Result<std::vector<uint8_t>> encode_delaunay2d(const Mesh& mesh, const EncodeOptions& options,
                                               EncodeReport* report) {
  planar::PlanarReport pr;
  QZ_TRY_ASSIGN(section, planar::encode_planar(mesh, options.quantization_bits, &pr));
  AttributeResult attrs;
  if (attr::has_attributes(mesh)) {
    std::vector<float> decoded;
    if (options.quantization_bits) {
      QZ_TRY_ASSIGN(m, planar::decode_planar(section, nullptr));
      decoded = std::move(m.positions);
    } else {
      decoded = positions_in_order(mesh, pr.vertex_order);
    }
    attrs = with_attributes(mesh, options, pr.vertex_order, pr.face_order, decoded);
  }
  const std::vector<uint8_t>& attributes = attrs.bytes;
  std::vector<Section> sections = {{uint8_t(SectionId::kDelaunay2D), section}};
  if (!attributes.empty()) sections.push_back({uint8_t(SectionId::kAttributes), attributes});
  const Extras extras = with_extras(mesh, pr.vertex_order, pr.face_order);
  extras.add_to(sections);
  std::vector<uint8_t> out = write_container(sections, kDelaunay2DFormat, extras.minor(attrs.minor));
  if (report) {
    *report = EncodeReport{};
    attrs.report(report);
    report->vertex_order = std::move(pr.vertex_order);
    report->face_order = std::move(pr.face_order);
    report->bytes_total = out.size();
    report->bytes_connectivity = pr.bytes_connectivity;
    report->bytes_geometry = pr.bytes_geometry;
    report->bytes_container = out.size() - section.size() - attributes.size();
    report->bytes_metadata = extras.metadata.size(), report->bytes_colors = extras.colors.size();
    report->format = kDelaunay2DFormat;
    report->geometry_mode = pr.grid == planar::Grid::kQuantized ? 1 : pr.grid == planar::Grid::kDecimal ? 3 : 4;
    report->decimals = pr.decimals;
    report->max_error = pr.max_error;
    report->flips = pr.flips;
    report->rounds = pr.rounds;
  }
  return out;
}

// free_from: vertices with this id or above are copies whose decoded position is dropped.
Result<std::vector<uint8_t>> encode_polygon(const Mesh& mesh, const EncodeOptions& options,
                                            EncodeReport* report, std::string fallback,
                                            uint32_t free_from = 0xffffffffu);

// Messy input (a repair section): the manifold pieces coded as usual, then the edits that
// restore the input, then attributes and metadata on the restored mesh.
Result<std::vector<uint8_t>> encode_repaired(const Mesh& mesh, const EncodeOptions& options, EncodeReport* report,
                                             const Status& why) {
  QZ_TRY_ASSIGN(pieces, repair::make_manifold(mesh));
  const uint32_t nv = uint32_t(mesh.vertex_count());
  EncodeReport inner;
  QZ_TRY_ASSIGN(coded, encode_polygon(pieces.mesh, options, &inner, {}, nv));
  QZ_TRY_ASSIGN(container, read_container(coded));
  // Decoder terms: decoded piece vertex d is piece vertex inner.vertex_order[d]; copies
  // (ids >= nv) merge into the decoded id of their input vertex, which keeps its own id.
  const std::vector<uint32_t>& order = inner.vertex_order;
  std::vector<uint32_t> rank(order.size()), final_id(order.size(), 0), vertex_order;
  for (uint32_t d = 0; d < order.size(); ++d) rank[order[d]] = d;
  repair::Edits edits;
  for (uint32_t d = 0; d < order.size(); ++d) {
    if (order[d] >= nv) {
      edits.merges.push_back({d, rank[pieces.original[order[d]]]});
    } else {
      final_id[d] = uint32_t(vertex_order.size());
      vertex_order.push_back(order[d]);
    }
  }
  std::vector<std::pair<uint32_t, uint32_t>> face_order;
  face_order.reserve(mesh.face_count());
  for (uint32_t i = 0; i < inner.face_order.size(); ++i) {
    const auto [piece_face, rot] = inner.face_order[i];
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
  // Attributes and metadata see the restored mesh, with the positions the decoder will have.
  std::vector<float> positions;
  if (attr::has_attributes(mesh)) {
    if (options.quantization_bits) {
      QZ_TRY_ASSIGN(decoded, decode(coded));
      for (uint32_t d = 0; d < order.size(); ++d)
        if (order[d] < nv) positions.insert(positions.end(), decoded.positions.begin() + 3 * size_t{d}, decoded.positions.begin() + 3 * size_t{d} + 3);
    } else {
      positions = positions_in_order(mesh, vertex_order);
    }
  }
  AttributeResult attrs = with_attributes(mesh, options, vertex_order, face_order, positions);
  const Extras extras = with_extras(mesh, vertex_order, face_order);
  std::vector<Section> sections = {container.sections[0], container.sections[1],
                                   {uint8_t(SectionId::kRepair), repair_bytes}};
  if (!attrs.bytes.empty()) sections.push_back({uint8_t(SectionId::kAttributes), attrs.bytes});
  extras.add_to(sections);
  const uint32_t major = kFormatMajor;  // the thesis's stream has no repair section
  std::vector<uint8_t> out = write_container(sections, major, extras.minor(attrs.minor));
  if (report) {
    *report = std::move(inner);
    attrs.report(report);
    report->vertex_order = std::move(vertex_order);
    report->face_order = std::move(face_order);
    report->bytes_total = out.size();
    report->bytes_metadata = extras.metadata.size(), report->bytes_colors = extras.colors.size();
    report->bytes_container = out.size() - report->bytes_connectivity - report->bytes_geometry - attrs.bytes.size();
    report->format = major;
    report->repaired = true;
    report->repair_merges = edits.merges.size(), report->repair_flips = edits.flips.size();
    report->repair_stored_faces = pieces.kept_out.size(), report->repair_detached_faces = pieces.detached_faces;
    report->repair_reason = why.message;
    report->repair_face = why.face;
  }
  return out;
}

}  // namespace

Result<std::vector<uint8_t>> encode(const Mesh& mesh, const EncodeOptions& options,
                                    EncodeReport* report) {
  if (auto s = check_mesh_arrays(mesh)) return *s;
  if (auto s = attr::check_attributes(mesh)) return *s;
  if (auto s = meta::check_metadata(mesh)) return *s;
  if (auto s = color::check_colors(mesh)) return *s;
  if (options.texcoord_bits > 30 || options.normal_bits > 30)
    return make_error(Error::kInvalidArgument, "attribute quantization bits must be 1..30 (0: lossless)");
  if (auto s = attr::check_quantizable(mesh, {options.texcoord_bits, options.normal_bits})) return *s;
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

namespace {

Result<std::vector<uint8_t>> encode_polygon(const Mesh& mesh, const EncodeOptions& options,
                                            EncodeReport* report, std::string fallback, uint32_t free_from) {
  if (options.format != kFormatMajor && options.format != kThesisFormat)
    return make_error(Error::kInvalidArgument,
                      "format " + std::to_string(options.format) + " cannot be asked for (8, the default, or 1: the "
                          "thesis's stream; 4 is Method::kDelaunay2D)");
  if (options.quantization_bits > 30)
    return make_error(Error::kInvalidArgument, "quantization bits must be 1..30 (0: lossless)");
  if (options.quantization_bits && options.format == kThesisFormat)
    return make_error(Error::kInvalidArgument, "quantization needs format 8 (format 1 stores raw float32 positions)");
  // The table reads the mesh's index array in place where it can (the mesh outlives it).
  QZ_TRY_ASSIGN(table, conn::build_edge_table(mesh, /*check_fans=*/true, /*borrow=*/true));
  if (table.polygon_count() && options.format == kThesisFormat) {
    const uint32_t f = table.input_face(conn::FaceId(table.quad_count()));
    Status s = make_error(Error::kNotQuad, "face " + std::to_string(f + 1) + " has " +
                                               std::to_string(mesh.face_degree(f)) +
                                               " corners; format 1 codes quads only (use the default format 8)");
    s.face = f;
    return s;
  }
  conn::ConquestOrder order;
  core::ByteWriter conn_bytes;
  uint32_t format = options.format;
  conn::ForwardCost cost;
  if (format == kFormatMajor) {
    auto v2 = conn::encode_forward_connectivity(table, &order, report ? &cost : nullptr);
    if (v2.ok()) {
      conn_bytes.bytes(v2.value());
    } else if (options.quantization_bits || table.polygon_count()) {
      return make_error(Error::kInvalidArgument,
                        "this mesh cannot be coded by format " + std::to_string(format) + ": " + v2.status().message);
    } else {
      fallback = v2.status().message;  // the forward hypothesis failed: keep the thesis stream
      format = kThesisFormat;
    }
  }
  if (format == kThesisFormat) {
    const conn::ConnectivityCode code = conn::encode_connectivity(table, &order);
    conn::write_connectivity_v1(code, conn_bytes);
  }
  // The Edge Table is done with; the geometry below is the encoder's memory peak without it.
  const bool has_polygons = table.polygon_count() > 0;
  table = conn::EdgeTable();
  // Positions in decoder order.
  std::vector<float> positions(mesh.positions.size());
  for (size_t i = 0; i < order.vertex_order.size(); ++i)
    for (int a = 0; a < 3; ++a) positions[3 * i + a] = mesh.positions[3 * size_t{order.vertex_order[i]} + a];
  core::ByteWriter geom;
  geom::GeometryChoice choice;
  if (format == kThesisFormat) {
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
    // Quantized, the positions are not needed afterwards (attributes are predicted from the
    // decoded ones, below): the last coding turns them into grid values in place.
    // Static residual tables where their bytes are negligible and their fixed frequencies fit
    // (docs/ALGORITHM.md 14).
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
    constexpr uint32_t kTablesFrom = 0;  // fuzzing puts the two-way pass under every input
#else
    constexpr uint32_t kTablesFrom = 65536;
#endif
    geom::TableUse tables = geom::TableUse::kNo;
    if (options.residual_coding == ResidualCoding::kTables) tables = geom::TableUse::kYes;
    if (options.residual_coding == ResidualCoding::kAuto && nv >= kTablesFrom)
      tables = geom::TableUse::kUnlessLarger;
    std::vector<uint8_t> g = any_free ? geom::encode_geometry(positions, topo, options.quantization_bits, &choice, {}, tables)
                                      : geom::encode_geometry_in_place(positions, topo, options.quantization_bits, &choice, {}, tables);
    if (any_free) {
      // Copies at their predictions cost nothing themselves but may predict their neighbours
      // worse than their true positions would: keep the smaller.
      geom::GeometryChoice c;
      std::vector<uint8_t> h = geom::encode_geometry_in_place(positions, topo, options.quantization_bits, &c, free, tables);
      if (h.size() < g.size()) g = std::move(h), choice = c;
    }
    if (options.quantization_bits) positions.clear();  // grid values now, not positions
    geom.bytes(g);
    if (attr::has_attributes(mesh) && options.quantization_bits) {
      QZ_TRY_ASSIGN(decoded, geom::decode_geometry(geom.buffer(), topo, nullptr));
      positions = std::move(decoded);
    }
  }
  AttributeResult attrs = with_attributes(mesh, options, order.vertex_order, order.face_order, positions);
  const std::vector<uint8_t>& attributes = attrs.bytes;
  std::vector<Section> sections = {{uint8_t(SectionId::kConnectivity), conn_bytes.buffer()},
                                   {uint8_t(SectionId::kGeometry), geom.buffer()}};
  if (!attributes.empty()) sections.push_back({uint8_t(SectionId::kAttributes), attributes});
  const Extras extras = with_extras(mesh, order.vertex_order, order.face_order);
  extras.add_to(sections);
  std::vector<uint8_t> out = write_container(sections, format, extras.minor(attrs.minor));
  if (report) {
    const size_t attribute_bytes = attributes.size();
    attrs.report(report);
    report->bytes_attributes = attribute_bytes;
    report->vertex_order = std::move(order.vertex_order);
    report->face_order = std::move(order.face_order);
    report->bytes_total = out.size();
    report->bytes_geometry = geom.size();
    report->bytes_connectivity = conn_bytes.size();
    report->bytes_container = out.size() - geom.size() - conn_bytes.size() - attributes.size();
    report->bytes_metadata = extras.metadata.size(), report->bytes_colors = extras.colors.size();
    report->format = format;
    report->fallback_reason = std::move(fallback);
    report->flips = report->rounds = 0;
    report->geometry_mode = uint32_t(choice.mode);
    report->decimals = choice.decimals;
    report->max_error = choice.max_error;
    if (format != kThesisFormat) {
      report->bytes_opcodes = cost.opcodes, report->bytes_holes = cost.holes;
      report->bytes_aux = cost.aux;
      report->bytes_headers = double(report->bytes_connectivity) - cost.opcodes - cost.holes - cost.aux;
    }
  }
  return out;
}

}  // namespace

Result<Mesh> decode(std::span<const uint8_t> data) {
  QZ_TRY_ASSIGN(p, parse(data));
  if (p.major == kDelaunay2DFormat) {
    QZ_TRY_ASSIGN(planar, planar::decode_planar(p.connectivity, nullptr));
    if (!p.attributes.empty())
      if (auto s = attr::decode_attributes(p.attributes, planar)) return *s;
    if (!p.metadata.empty())
      if (auto s = meta::decode_metadata(p.metadata, planar)) return *s;
    if (!p.colors.empty())
      if (auto s = color::decode_colors(p.colors, planar)) return *s;
    return planar;
  }
  QZ_TRY_ASSIGN(faces, decode_faces(p, nullptr, nullptr));
  Mesh m;
  {
    const geom::Topology topo = decoder_topology(p, faces);
    if (auto bad = check_decoded(faces, topo))
      return make_error(Error::kCorrupt, "decoded mesh is not a manifold: " + *bad);
    std::vector<std::pair<uint32_t, uint32_t>>().swap(faces.unverified_edges);  // checked: freed
    if (p.major == kThesisFormat) {
      m.positions.resize(3ull * p.vertex_count);
      core::ByteReader g(p.geometry);
      for (float& x : m.positions) x = g.f32();
    } else {
      QZ_TRY_ASSIGN(positions, geom::decode_geometry(p.geometry, topo, nullptr));
      m.positions = std::move(positions);
    }
  }
  m.face_indices = std::move(faces.corners);
  if (!faces.offsets.empty()) {
    m.face_offsets = std::move(faces.offsets);
  } else if (!m.face_indices.empty()) {
    m.face_offsets.resize(m.face_indices.size() / 4 + 1);
    for (size_t f = 0; f < m.face_offsets.size(); ++f) m.face_offsets[f] = uint32_t(4 * f);
  }
  if (p.repaired)
    if (auto s = repair::apply_edits(p.repair, m)) return *s;
  if (!p.attributes.empty())
    if (auto s = attr::decode_attributes(p.attributes, m)) return *s;
  if (!p.metadata.empty())
    if (auto s = meta::decode_metadata(p.metadata, m)) return *s;
  if (!p.colors.empty())
    if (auto s = color::decode_colors(p.colors, m)) return *s;
  return m;
}

Result<StreamInfo> inspect(std::span<const uint8_t> data) {
  QZ_TRY_ASSIGN(p, parse(data));
  StreamInfo s;
  uint64_t final_vertices = 0, final_faces = 0;  // repaired: after the edits
  s.repaired = p.repaired;
  if (!p.attributes.empty() || !p.metadata.empty() || !p.colors.empty() || p.repaired) {
    // Decoding everything is the only full check of these sections.
    QZ_TRY_ASSIGN(full, decode(data));
    if (p.repaired) {
      final_vertices = full.vertex_count(), final_faces = full.face_count();
      core::ByteReader r(p.repair);
      s.repair_flips = r.varint();
      for (uint64_t i = 0; i < s.repair_flips; ++i) r.varint();
      s.repair_merges = r.varint();
      for (uint64_t i = 0; i < 2 * s.repair_merges; ++i) r.varint();
      s.repair_stored_faces = r.varint();
    }
    s.bytes_attributes = p.attributes.size();
    s.texcoords = full.texcoords.size() / 2, s.normals = full.normals.size() / 3;
    s.bytes_metadata = p.metadata.size();
    s.face_tags = full.face_tags.size(), s.material_libraries = full.material_libraries.size();
    s.bytes_colors = p.colors.size(), s.colors = !full.colors.empty();
  }
  if (p.major == kDelaunay2DFormat) {
    planar::PlanarReport info;
    QZ_TRY_ASSIGN(mesh, planar::decode_planar(p.connectivity, &info));
    s.format_major = p.major, s.format_minor = p.minor;
    s.method = Method::kDelaunay2D;
    s.vertices = mesh.vertex_count(), s.faces = mesh.face_count(), s.polygons = mesh.face_count();
    s.holes = info.loops, s.flips = info.flips, s.rounds = info.rounds;
    s.geometry_mode = info.grid == planar::Grid::kQuantized ? 1 : info.grid == planar::Grid::kDecimal ? 3 : 4;
    s.quantization_bits = info.bits, s.decimals = info.decimals;
    s.bytes_total = data.size();
    s.bytes_connectivity = info.bytes_connectivity, s.bytes_geometry = info.bytes_geometry;
    s.bytes_container = data.size() - p.connectivity.size() - p.attributes.size();
    s.bytes_headers = double(s.bytes_connectivity);
    return s;
  }
  s.format_major = p.major;
  s.format_minor = p.minor;
  s.vertices = p.vertex_count;
  s.bytes_total = data.size();
  s.bytes_geometry = p.geometry.size();
  s.bytes_connectivity = p.connectivity.size();
  s.bytes_container = data.size() - p.geometry.size() - p.connectivity.size() - p.attributes.size();
  conn::ForwardCost cost;
  conn::ConnectivityCode v1;
  QZ_TRY_ASSIGN(faces, decode_faces(p, &cost, &v1));
  s.faces = faces.count();
  {
    // The same final check as decode(): inspect() accepts exactly the streams decode() does.
    const geom::Topology topo = decoder_topology(p, faces);
    if (auto bad = check_decoded(faces, topo))
      return make_error(Error::kCorrupt, "decoded mesh is not a manifold: " + *bad);
  }
  if (p.repaired) s.vertices = final_vertices, s.faces = final_faces;
  if (p.major == kFormatMajor) {
    const geom::Topology topo = decoder_topology(p, faces);
    geom::GeometryChoice g;
    QZ_TRY_ASSIGN(positions, geom::decode_geometry(p.geometry, topo, &g));
    s.geometry_mode = uint32_t(g.mode);
    s.quantization_bits = g.bits;
    s.decimals = g.decimals;
    s.mirror_axis = uint32_t(g.mirror_axis + 1);
    s.residual_tables = g.tables;
  }
  if (p.major == kThesisFormat) {
    s.holes = v1.hole_count;
    s.components = v1.roots.size();
    s.opcodes = v1.ops.size();
    s.handles = v1.handles.size();
    // Exact sizes of the v1 parts.
    s.bytes_opcodes = double((v1.ops.size() + 1) / 2);
    core::ByteWriter with_handles, without_handles;
    conn::write_connectivity_v1(v1, with_handles);
    conn::ConnectivityCode no_handles = v1;
    no_handles.handles.clear();
    conn::write_connectivity_v1(no_handles, without_handles);
    s.bytes_aux = double(with_handles.size() - without_handles.size()) + 1;  // +1: nonzero count varint
    size_t hole_bytes = 0;
    for (uint32_t k : v1.hole_degrees) hole_bytes += k - 3 < 128 ? 1 : 2;
    hole_bytes += (std::accumulate(v1.hole_degrees.begin(), v1.hole_degrees.end(), size_t{0},
                                   [](size_t a, uint32_t k) { return a + 2 * k - 3; }) + 7) / 8;
    s.bytes_holes = double(hole_bytes);
  } else {
    QZ_TRY_ASSIGN(h, conn::read_forward_header(p.connectivity));
    s.holes = h.hole_count;
    s.polygons = h.polygon_count;
    s.components = h.component_count;
    s.opcodes = h.quad_count + h.polygon_count + h.hole_count - h.component_count;
    s.bytes_opcodes = cost.opcodes, s.bytes_holes = cost.holes, s.bytes_aux = cost.aux;
  }
  s.bytes_headers = double(s.bytes_connectivity) - s.bytes_opcodes - s.bytes_holes - s.bytes_aux;
  return s;
}

Result<ThesisFiles> thesis_files(const Mesh& mesh) {
  QZ_TRY_ASSIGN(table, conn::build_edge_table(mesh));
  if (table.polygon_count()) {
    const uint32_t f = table.input_face(conn::FaceId(table.quad_count()));
    Status s = make_error(Error::kNotQuad, "face " + std::to_string(f + 1) +
                                               " is not a quad; the thesis's files describe quad meshes");
    s.face = f;
    return s;
  }
  const conn::ConnectivityCode code = conn::encode_connectivity(table, nullptr);
  ThesisFiles out;
  size_t hole = 0, bit = 0;
  for (size_t i = 0; i < code.ops.size(); ++i) {
    if (i) out.codes += (i % 16 == 0) ? '\n' : ' ';
    const uint8_t op = code.ops[i];
    if (op != conn::kOpHole) {
      out.codes += 'Q';
      out.codes += std::to_string(op);
      continue;
    }
    const uint32_t k = code.hole_degrees[hole++];
    out.codes += "HOLE:" + std::to_string(k) + ":";
    for (uint32_t j = 0; j + 2 < k; ++j) out.codes += char('0' + code.hole_bits[bit++]);
    out.codes += ':';
    for (uint32_t j = 1; j < k; ++j) out.codes += char('0' + code.hole_bits[bit++]);
  }
  if (!out.codes.empty()) out.codes += '\n';
  for (const conn::HandleRecord& h : code.handles)
    out.handles += std::to_string(h.face) + " " + std::to_string(h.local) + " " +
                   std::to_string(h.gate_face) + " " + std::to_string(h.gate_local) + "\n";
  return out;
}

}  // namespace quadzip
