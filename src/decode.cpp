// decode(): a stream's layout, then the one decoding path of stream/mesh_decoder.h.
#include "quadzip/quadzip.h"
#include "stream/layout.h"
#include "stream/mesh_decoder.h"

namespace quadzip {

Result<Mesh> decode(std::span<const uint8_t> data) { return decode(data, DecodeOptions{}); }

Result<Mesh> decode(std::span<const uint8_t> data, const DecodeOptions& options) {
  auto layout = stream::parse_layout(data);
  if (!layout.ok()) return layout.status();
  return stream::decode_layout(layout.value(), nullptr, options.threads);
}

}  // namespace quadzip
