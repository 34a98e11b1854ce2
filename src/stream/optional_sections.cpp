// The encoding half of the optional sections (optional_sections_decode.cpp has the other, so
// that a decoder-only build, such as the WebAssembly one, links no encoder).
#include "stream/optional_sections.h"

#include "attributes/corner_attributes.h"
#include "colors/vertex_colors.h"
#include "metadata/face_tags.h"

namespace quadzip::stream {
namespace {

struct SectionEncoder {
  SectionId id;
  bool (*present)(const Mesh&);
  // Section bytes; *minor gets the minor version they need.
  std::vector<uint8_t> (*encode)(const Mesh&, const DecodedOrder&, const EncodeOptions&, EncodeReport*, uint32_t* minor);
};

std::vector<uint8_t> encode_attributes(const Mesh& m, const DecodedOrder& o, const EncodeOptions& options,
                                       EncodeReport* report, uint32_t* minor) {
  const attr::Quantization bits{options.texcoord_bits, options.normal_bits};
  EncodeReport unused;
  EncodeReport& r = report ? *report : unused;
  r.texcoord_bits = bits.texcoord_bits, r.normal_bits = bits.normal_bits;
  return attr::encode_attributes(m, {o.face_order, o.rank}, bits, o.positions, minor, &r.texcoord_order,
                                 &r.normal_order, &r.texcoord_max_error, &r.normal_max_error);
}

std::vector<uint8_t> encode_metadata(const Mesh& m, const DecodedOrder& o, const EncodeOptions&, EncodeReport*,
                                     uint32_t* minor) {
  *minor = 3;
  return meta::encode_metadata(m, o.face_order, o.corners, o.offsets);
}

bool has_colors(const Mesh& m) { return !m.colors.empty(); }
std::vector<uint8_t> encode_colors(const Mesh& m, const DecodedOrder& o, const EncodeOptions& options,
                                   EncodeReport* report, uint32_t* minor) {
  if (report) report->color_bits = options.color_bits;
  return color::encode_colors(m, o.vertex_order, o.corners, o.offsets, minor, options.color_bits == 8,
                              report ? &report->color_max_error : nullptr);
}

constexpr SectionEncoder kEncoders[] = {
    {SectionId::kAttributes, attr::has_attributes, encode_attributes},
    {SectionId::kMetadata, meta::has_metadata, encode_metadata},
    {SectionId::kColors, has_colors, encode_colors},
};
static_assert(in_stream_order(kEncoders));

}  // namespace

DecodedOrder decoded_order(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                           std::span<const std::pair<uint32_t, uint32_t>> face_order,
                           std::span<const float> decoded_positions) {
  DecodedOrder o{vertex_order, face_order, decoded_positions, {}, {}, {}};
  o.rank.assign(mesh.vertex_count(), 0);
  for (uint32_t i = 0; i < vertex_order.size(); ++i) o.rank[vertex_order[i]] = i;
  o.corners.reserve(mesh.face_indices.size());
  o.offsets.reserve(face_order.size() + 1);
  o.offsets.push_back(0);
  for (auto [f, rot] : face_order) {
    const auto c = mesh.face(f);
    for (size_t j = 0; j < c.size(); ++j) o.corners.push_back(o.rank[c[(rot + j) % c.size()]]);
    o.offsets.push_back(uint32_t(o.corners.size()));
  }
  return o;
}

std::optional<Status> check_optional_sections(const Mesh& mesh, const EncodeOptions& options) {
  if (auto s = attr::check_attributes(mesh)) return s;
  if (auto s = meta::check_metadata(mesh)) return s;
  if (auto s = color::check_colors(mesh)) return s;
  if (options.texcoord_bits > 30 || options.normal_bits > 30)
    return Status{Error::kInvalidArgument, "attribute quantization bits must be 1..30 (0: lossless)"};
  if (options.color_bits != 0 && options.color_bits != 8)
    return Status{Error::kInvalidArgument, "colour quantization bits must be 8 (0: lossless)"};
  return attr::check_quantizable(mesh, {options.texcoord_bits, options.normal_bits});
}

bool needs_decoded_positions(const Mesh& mesh) { return attr::has_attributes(mesh); }

size_t EncodedSections::bytes(SectionId id) const {
  for (const auto& [i, b] : sections)
    if (i == id) return b.size();
  return 0;
}

void EncodedSections::add_to(std::vector<Section>& out) const {
  for (const auto& [id, b] : sections) out.push_back({uint8_t(id), b});
}

EncodedSections encode_optional_sections(const Mesh& mesh, std::span<const uint32_t> vertex_order,
                                         std::span<const std::pair<uint32_t, uint32_t>> face_order,
                                         std::span<const float> decoded_positions, const EncodeOptions& options,
                                         EncodeReport* report) {
  EncodedSections out;
  std::optional<DecodedOrder> order;  // a pass over every corner: only for a mesh with a section
  for (const SectionEncoder& k : kEncoders) {
    if (!k.present(mesh)) continue;
    if (!order) order = decoded_order(mesh, vertex_order, face_order, decoded_positions);
    uint32_t minor = 0;
    std::vector<uint8_t> bytes = k.encode(mesh, *order, options, report, &minor);
    if (bytes.empty()) continue;
    out.minor = std::max(out.minor, minor);
    out.sections.emplace_back(k.id, std::move(bytes));
  }
  if (report) {
    report->bytes_attributes = out.bytes(SectionId::kAttributes);
    report->bytes_metadata = out.bytes(SectionId::kMetadata);
    report->bytes_colors = out.bytes(SectionId::kColors);
  }
  return out;
}

}  // namespace quadzip::stream
