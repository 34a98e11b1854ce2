// The decoding half of the optional sections: each section the stream has, applied in stream order.
#include "attributes/corner_attributes.h"
#include "colors/vertex_colors.h"
#include "metadata/face_tags.h"
#include "stream/optional_sections.h"

namespace quadzip::stream {
namespace {

struct SectionDecoder {
  SectionId id;
  std::optional<Status> (*decode)(std::span<const uint8_t>, Mesh&);
};

constexpr SectionDecoder kDecoders[] = {
    {SectionId::kAttributes, attr::decode_attributes},
    {SectionId::kMetadata, meta::decode_metadata},
    {SectionId::kColors, color::decode_colors},
};
static_assert(in_stream_order(kDecoders));

}  // namespace

std::optional<Status> decode_optional_sections(const Container& container, Mesh& mesh) {
  for (const SectionDecoder& k : kDecoders) {
    const std::span<const uint8_t> bytes = container.find(k.id);
    if (bytes.empty()) continue;
    if (auto s = k.decode(bytes, mesh)) return s;
  }
  return std::nullopt;
}

}  // namespace quadzip::stream
