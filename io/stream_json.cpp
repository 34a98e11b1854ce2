// The JSON description of a stream: `quadzip info --json`'s keys and order, for every tool.
#include <string>

#include "quadzip/io/json.h"

namespace quadzip::io {

namespace {

double bits_per_vertex(size_t bytes, uint64_t vertices) { return vertices ? 8.0 * double(bytes) / double(vertices) : 0.0; }

}  // namespace

std::string stream_info_json(const StreamInfo& s, std::optional<std::string_view> file) {
  JsonObject o;
  if (file) o.add("file", *file);
  o.add("kind", "qz").add("format_version", std::to_string(s.format_major) + "." + std::to_string(s.format_minor));
  const bool planar = s.method == Method::kDelaunay2D;
  if (planar) {
    o.add("method", "delaunay2d").add("vertices", s.vertices).add("faces", s.faces).add("border_loops", s.holes);
    o.add("flips", s.flips).add("rounds", s.rounds);
  } else {
    o.add("vertices", s.vertices).add("faces", s.faces).add("holes", s.holes).add("components", s.components);
    o.add("opcodes", s.opcodes).add("handles", s.handles);
    if (s.parts) o.add("parts", s.parts);  // streams in parts only (their cut borders count as holes)
    if (s.face_list) o.add("connectivity_coding", "face list");  // messy input coded as its faces
    if (s.split_copies) o.add("split_copies", s.split_copies);    // coded welded
  }
  o.add("bytes_total", s.bytes_total).add("bytes_container", s.bytes_container);
  o.add("bytes_connectivity", s.bytes_connectivity).add("bytes_geometry", s.bytes_geometry);
  o.add("bpv_connectivity", bits_per_vertex(s.bytes_connectivity, s.vertices), 4);
  if (!planar) {
    JsonObject split;
    split.add("opcodes", s.bytes_opcodes, 1).add("holes", s.bytes_holes, 1);
    split.add(s.format_major == 1 ? "handles" : "aux_tokens", s.bytes_aux, 1).add("headers", s.bytes_headers, 1);
    o.add("connectivity_split", split);
  }
  o.add("geometry_mode", describe_geometry(s)).add("quantization_bits", s.quantization_bits);
  if (!planar) {
    o.add("mirror_axis", s.mirror_axis ? std::string(1, "xyz"[(s.mirror_axis - 1) % 3]) : std::string("none"));
    o.add("residuals", std::string(s.residual_tables ? "tables" : s.residual_models_shared ? "adaptive, shared" : "adaptive") +
                           (s.residual_plane ? ", plane" : ""));
    o.add("position_order", s.traversal_order ? "traversal" : "conquest");
  }
  o.add("bytes_attributes", s.bytes_attributes).add("texcoords", s.texcoords).add("normals", s.normals);
  if (!s.texcoord_coding.empty()) o.add("bytes_texcoords", s.bytes_texcoords).add("texcoord_coding", s.texcoord_coding);
  if (!s.normal_coding.empty()) o.add("bytes_normals", s.bytes_normals).add("normal_coding", s.normal_coding);
  o.add("bytes_metadata", s.bytes_metadata).add("face_tags", s.face_tags);
  o.add("material_libraries", s.material_libraries);
  if (s.colors) o.add("bytes_colors", s.bytes_colors).add("color_coding", s.color_coding);
  return o.str();
}

}  // namespace quadzip::io
