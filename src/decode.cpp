// decode(): a stream's layout, then the one decoding path of stream/mesh_decoder.h.
#include "quadzip/quadzip.h"
#include "chunks/chunked_decoder.h"
#include "core/status.h"
#include "stream/layout.h"
#include "stream/mesh_decoder.h"

namespace quadzip {

Result<Mesh> decode(std::span<const uint8_t> data) { return decode(data, DecodeOptions{}); }

Result<Mesh> decode(std::span<const uint8_t> data, const DecodeOptions& options) {
  auto layout = stream::parse_layout(data);
  if (!layout.ok()) return layout.status();
  return stream::decode_layout(layout.value(), nullptr, options.threads);
}

namespace {
// A repair section or an optional section works on the whole mesh.
bool needs_whole_mesh(const stream::StreamLayout& p) {
  return p.repaired || !p.splits.empty() || !p.container.optional.empty();
}
}  // namespace

bool decodes_in_parts(std::span<const uint8_t> data) {
  // (decode_parts() or decode() verifies the checksum when it reads the same bytes)
  auto layout = stream::parse_layout(data, Checksum::kSkip);
  return layout.ok() && !needs_whole_mesh(layout.value());
}

std::optional<Status> decode_parts(std::span<const uint8_t> data, PartSink& sink, const DecodeOptions& options) {
  auto layout = stream::parse_layout(data);
  if (!layout.ok()) return layout.status();
  const stream::StreamLayout& p = layout.value();
  if (needs_whole_mesh(p))
    return make_error(Error::kInvalidArgument,
                      "this stream's mesh needs the whole of it (a repair or split section, or attributes, "
                      "metadata or colours): decode() it");
  if (!p.parts.empty()) return chunks::decode_parts(p, sink, options.threads);
  auto mesh = stream::decode_layout(p, nullptr, options.threads);
  if (!mesh.ok()) return mesh.status();
  const Mesh& m = mesh.value();
  StreamTotals totals;
  totals.vertices = m.vertex_count(), totals.faces = m.face_count(), totals.corners = m.face_indices.size();
  if (!sink.begin(totals)) return make_error(Error::kInvalidArgument, "stopped by the caller");
  DecodedPart whole;
  whole.positions = m.positions, whole.face_offsets = m.face_offsets, whole.corners = m.face_indices;
  if (!sink.prepare(whole) || !sink.part(whole)) return make_error(Error::kInvalidArgument, "stopped by the caller");
  return std::nullopt;
}

}  // namespace quadzip
