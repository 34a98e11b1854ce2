#include "stream/layout.h"

#include "core/byte_io.h"
#include "core/status.h"

namespace quadzip::stream {

Result<StreamLayout> parse_layout(std::span<const uint8_t> data) {
  QZ_TRY_ASSIGN(c, read_container(data));
  StreamLayout p;
  p.kind = c.kind, p.major = c.major, p.minor = c.minor;
  if (c.kind == StreamKind::kDelaunay2D) {
    if (c.sections.size() != 1 || c.sections[0].id != uint8_t(SectionId::kDelaunay2D))
      return make_error(Error::kCorrupt, "expected one delaunay2d section");
    p.connectivity = c.sections[0].bytes;
    p.container = std::move(c);
    return p;
  }
  // A repair section follows the geometry when the input was messy (never in the thesis's stream).
  const bool polygon = c.kind == StreamKind::kPolygon;
  const bool repaired = polygon && c.sections.size() == 3;
  if (c.sections.size() != 2u + repaired || c.sections[0].id != uint8_t(SectionId::kConnectivity) ||
      c.sections[1].id != uint8_t(SectionId::kGeometry) ||
      (repaired && c.sections[2].id != uint8_t(SectionId::kRepair)))
    return make_error(Error::kCorrupt, polygon ? "expected connectivity and geometry sections, then at most a repair section"
                                               : "expected a connectivity and a geometry section");
  p.connectivity = c.sections[0].bytes, p.geometry = c.sections[1].bytes;
  if (repaired) p.repair = c.sections[2].bytes;
  p.repaired = repaired;
  // The vertex count leads every connectivity layout.
  core::ByteReader r(p.connectivity);
  const uint64_t nv = r.varint();
  if (!r.ok() || nv > 0xfffffffeull) return make_error(Error::kTruncated, "connectivity header truncated");
  p.vertex_count = static_cast<uint32_t>(nv);
  if (c.kind == StreamKind::kThesis && p.geometry.size() != 12ull * p.vertex_count)
    return make_error(Error::kCorrupt, "geometry section size does not match the vertex count");
  p.container = std::move(c);
  return p;
}

}  // namespace quadzip::stream
