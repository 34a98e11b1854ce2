// inspect(): the facts of a stream, from one decoding (the same as decode()'s, so inspect()
// accepts exactly the streams decode() does) and the sizes of its sections; and decode() with
// those facts, from the same single decoding.
#include <numeric>
#include <string>

#include "attributes/corner_attributes.h"
#include "colors/vertex_colors.h"
#include "connectivity/thesis_stream.h"
#include "core/byte_io.h"
#include "core/status.h"
#include "quadzip/quadzip.h"
#include "stream/layout.h"
#include "stream/mesh_decoder.h"

namespace quadzip {
namespace {

// The thesis stream's parts, exactly: opcodes at 4 bits, HOLE records, handle records.
void thesis_split(const conn::ConnectivityCode& v1, StreamInfo& s) {
  s.holes = v1.hole_count;
  s.components = v1.roots.size();
  s.opcodes = v1.ops.size();
  s.handles = v1.handles.size();
  s.bytes_opcodes = double((v1.ops.size() + 1) / 2);
  core::ByteWriter with_handles, without_handles;
  conn::write_thesis_stream(v1, with_handles);
  conn::ConnectivityCode no_handles = v1;
  no_handles.handles.clear();
  conn::write_thesis_stream(no_handles, without_handles);
  s.bytes_aux = double(with_handles.size() - without_handles.size()) + 1;  // +1: nonzero count varint
  size_t hole_bytes = 0;
  for (uint32_t k : v1.hole_degrees) hole_bytes += k - 3 < 128 ? 1 : 2;
  hole_bytes += (std::accumulate(v1.hole_degrees.begin(), v1.hole_degrees.end(), size_t{0},
                                 [](size_t a, uint32_t k) { return a + 2 * k - 3; }) + 7) / 8;
  s.bytes_holes = double(hole_bytes);
}

}  // namespace

std::string describe_geometry(const StreamInfo& s, bool details) {
  const std::string mirror =
      details && s.mirror_axis ? std::string(", mirror copies about ") + "xyz"[(s.mirror_axis - 1) % 3] : "";
  const std::string tables = std::string(details && s.residual_tables ? ", residual tables" : "") +
                             (details && s.residual_models_shared ? ", shared residual models" : "") +
                             (details && s.residual_plane ? ", plane residuals" : "") +
                             (details && s.traversal_order ? ", in traversal order" : "");
  switch (s.geometry_mode) {
    case 1: return "quantized to " + std::to_string(s.quantization_bits) + " bits" + mirror + tables;
    case 2: return "lossless float32 (predicted)" + tables;
    case 3: return "lossless decimal grid, " + std::to_string(s.decimals) + " decimals" + mirror + tables;
    case 4: return "lossless binary grid";
    default: return "raw float32";
  }
}

namespace {

// The facts of a decoded stream: its layout p, what the decoder saw, the mesh it made.
Result<StreamInfo> facts_of(std::span<const uint8_t> data, const stream::StreamLayout& p, const stream::DecodeFacts& facts,
                            const Mesh& mesh) {
  StreamInfo s;
  s.format_major = p.major, s.format_minor = p.minor;
  s.vertices = mesh.vertex_count(), s.faces = mesh.face_count();  // after the repair edits, if any
  s.bytes_total = data.size();
  const std::span<const uint8_t> attributes = p.container.find(SectionId::kAttributes);
  const std::span<const uint8_t> metadata = p.container.find(SectionId::kMetadata);
  const std::span<const uint8_t> colors = p.container.find(SectionId::kColors);
  s.bytes_attributes = attributes.size();
  s.texcoords = mesh.texcoords.size() / 2, s.normals = mesh.normals.size() / 3;
  if (!attributes.empty()) {
    const auto [uv, n] = attr::describe_attributes(attributes);
    s.bytes_texcoords = uv.bytes, s.texcoord_coding = uv.words;
    s.bytes_normals = n.bytes, s.normal_coding = n.words;
  }
  s.bytes_metadata = metadata.size();
  s.face_tags = mesh.face_tags.size(), s.material_libraries = mesh.material_libraries.size();
  s.bytes_colors = colors.size(), s.colors = !mesh.colors.empty();
  if (s.colors) s.color_coding = color::describe_colors(colors);
  if (p.kind == StreamKind::kDelaunay2D) {
    const planar::PlanarReport& info = facts.planar;
    s.method = Method::kDelaunay2D;
    s.polygons = mesh.face_count();
    s.holes = info.loops, s.flips = info.flips, s.rounds = info.rounds;
    s.geometry_mode = info.grid == planar::Grid::kQuantized ? 1 : info.grid == planar::Grid::kDecimal ? 3 : 4;
    s.quantization_bits = info.bits, s.decimals = info.decimals;
    s.bytes_connectivity = info.bytes_connectivity, s.bytes_geometry = info.bytes_geometry;
    s.bytes_container = data.size() - p.connectivity.size() - attributes.size();
    s.bytes_headers = double(s.bytes_connectivity);
    return s;
  }
  s.repaired = p.repaired;
  s.face_list = p.face_list;
  s.split_copies = facts.split_copies;
  if (p.repaired) {
    s.repair_flips = facts.edits.flips.size(), s.repair_merges = facts.edits.merges.size();
    s.repair_stored_faces = facts.edits.extra_offsets.size() - 1;
    s.repair_repeated_faces = facts.edits.repeats.size();
  }
  // A stream in parts: its sections' sums (the parts section counts as connectivity).
  std::vector<stream::StreamLayout::Part> parts = p.parts;
  if (parts.empty()) parts.push_back({p.connectivity, p.geometry, p.vertex_count});
  s.parts = p.parts.size();
  s.bytes_connectivity = p.parts_section.size();
  for (const auto& part : parts) s.bytes_geometry += part.geometry.size(), s.bytes_connectivity += part.connectivity.size();
  s.bytes_container = data.size() - s.bytes_geometry - s.bytes_connectivity - attributes.size();
  if (p.kind == StreamKind::kThesis) {
    thesis_split(facts.thesis, s);
  } else {
    const geom::GeometryChoice& g = facts.geometry;
    s.geometry_mode = uint32_t(g.mode);
    s.quantization_bits = g.bits;
    s.decimals = g.decimals;
    s.mirror_axis = uint32_t(g.mirror_axis + 1);
    s.residual_tables = g.tables;
    s.residual_models_shared = g.shared_models;
    s.traversal_order = g.traversal_order;
    s.residual_plane = g.plane_residuals;
    if (p.face_list)  // no conquest: no holes, components or opcodes counted
      for (size_t f = 0; f < mesh.face_count(); ++f) s.polygons += mesh.face_degree(f) != 4;
    for (const auto& part : parts) {
      if (p.face_list) break;
      QZ_TRY_ASSIGN(h, conn::read_forward_header(part.connectivity));
      s.holes += h.hole_count;
      s.polygons += h.polygon_count;
      s.components += h.component_count;
      s.opcodes += h.quad_count + h.polygon_count + h.hole_count - h.component_count;
    }
    s.bytes_opcodes = facts.cost.opcodes, s.bytes_holes = facts.cost.holes, s.bytes_aux = facts.cost.aux;
  }
  s.bytes_headers = double(s.bytes_connectivity) - s.bytes_opcodes - s.bytes_holes - s.bytes_aux;
  return s;
}

}  // namespace

Result<Mesh> decode(std::span<const uint8_t> data, StreamInfo* info, const DecodeOptions& options) {
  if (!info) return decode(data, options);
  QZ_TRY_ASSIGN(p, stream::parse_layout(data));
  stream::DecodeFacts facts;
  QZ_TRY_ASSIGN(mesh, stream::decode_layout(p, &facts, options.threads));
  QZ_TRY_ASSIGN(s, facts_of(data, p, facts, mesh));
  *info = std::move(s);
  return mesh;
}

Result<StreamInfo> inspect(std::span<const uint8_t> data) {
  StreamInfo info;
  if (auto mesh = decode(data, &info); !mesh.ok()) return mesh.status();
  return info;
}

}  // namespace quadzip
