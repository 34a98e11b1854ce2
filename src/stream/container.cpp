// Container framing. The CRC covers the whole payload so that corruption which would still
// decode to *some* valid mesh (design/connectivity.md 8: 362 of 5,000 mutations) is caught.
#include "stream/container.h"

#include <algorithm>
#include <string>

#include "core/byte_io.h"
#include "core/crc32.h"
#include "core/status.h"
#include "quadzip/quadzip.h"  // the format versions

namespace quadzip {
namespace {
constexpr uint8_t kMagic[4] = {'Q', 'Z', 'I', 'P'};
}

std::vector<uint8_t> write_container(std::span<const Section> sections, uint32_t major, uint32_t minor) {
  core::ByteWriter payload;
  for (const Section& s : sections) {
    payload.u8(s.id);
    payload.varint(s.bytes.size());
    payload.bytes(s.bytes);
  }
  core::ByteWriter out;
  out.bytes(kMagic);
  out.u8(static_cast<uint8_t>(major));
  // The minor version of the newest feature used (optional sections, parts, plane residuals);
  // streams without one stay x.0.
  bool optional = false;
  for (const Section& s : sections) optional = optional || s.id >= 128 || s.id == uint8_t(SectionId::kParts);
  out.u8(static_cast<uint8_t>(optional ? std::max(minor, 1u) : minor));
  out.u16(0);
  out.u64(payload.size());
  out.u32(core::crc32(payload.buffer()));
  out.bytes(payload.buffer());
  return std::move(out.buffer());
}

Result<ContainerHeader> read_header(std::span<const uint8_t> data) {
  if (data.size() < 4 || !std::equal(kMagic, kMagic + 4, data.begin()))
    return make_error(Error::kBadMagic, "not a quadzip file (bad magic)");
  if (data.size() < kHeaderSize) return make_error(Error::kTruncated, "header truncated");
  core::ByteReader in(data.subspan(4));
  ContainerHeader c;
  c.major = in.u8();
  c.minor = in.u8();
  const uint16_t flags = in.u16();
  c.payload_size = in.u64();
  c.crc = in.u32();
  const std::string version = std::to_string(c.major) + "." + std::to_string(c.minor);
  switch (c.major) {
    case kThesisFormat: c.kind = StreamKind::kThesis; break;
    case kDelaunay2DFormat: c.kind = StreamKind::kDelaunay2D; break;
    case kFormatMajor: c.kind = StreamKind::kPolygon; break;
    default:
      return make_error(Error::kUnsupportedVersion,
                        c.major < kFormatMajor
                            ? "format version " + version + " was a development version that this build no longer reads "
                              "(it reads " + std::to_string(kFormatMajor) + ".x, and 1.x and 4.x); encode the mesh again"
                            : "format version " + version + " is newer than this build (it reads up to " +
                              std::to_string(kFormatMajor) + ".x)");
  }
  if (flags != 0) return make_error(Error::kCorrupt, "unknown header flags");
  return c;
}

bool is_known_optional(uint8_t id) {
  return id == uint8_t(SectionId::kAttributes) || id == uint8_t(SectionId::kMetadata) || id == uint8_t(SectionId::kColors);
}

Result<Container> read_container(std::span<const uint8_t> data, Checksum checksum) {
  QZ_TRY_ASSIGN(header, read_header(data));
  Container c;
  c.major = header.major, c.minor = header.minor, c.kind = header.kind;
  const uint64_t size = header.payload_size;
  const uint32_t crc = header.crc;
  if (size > data.size() - kHeaderSize)
    return make_error(Error::kTruncated, "file truncated: payload of " + std::to_string(size) +
                                             " bytes declared, " +
                                             std::to_string(data.size() - kHeaderSize) + " present");
  if (size < data.size() - kHeaderSize)
    return make_error(Error::kCorrupt, "trailing bytes after the payload");
  auto payload = data.subspan(kHeaderSize);
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  if (checksum == Checksum::kVerify && core::crc32(payload) != crc)
    return make_error(Error::kChecksumMismatch, "checksum mismatch: the file is corrupted");
#else
  (void)crc, (void)checksum;  // fuzzing builds skip it, so that mutations reach the decoders proper
#endif
  core::ByteReader p(payload);
  while (p.remaining() > 0) {
    const uint8_t id = p.u8();
    const uint64_t len = p.varint();
    if (!p.ok() || len > p.remaining()) return make_error(Error::kCorrupt, "bad section size");
    auto bytes = p.bytes(len);
    if (is_known_optional(id)) {
      for (const Section& s : c.optional)
        if (s.id == id) return make_error(Error::kCorrupt, "two optional sections with id " + std::to_string(id));
      c.optional.push_back({id, bytes});
    } else if (id < 128) {
      c.sections.push_back({id, bytes});
    }  // else: an optional section of a later minor version

  }
  return c;
}

}  // namespace quadzip
