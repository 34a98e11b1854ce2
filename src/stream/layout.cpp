#include "stream/layout.h"

#include <string>

#include "chunks/stitch.h"

#include "core/byte_io.h"
#include "core/status.h"

namespace quadzip::stream {

Result<uint32_t> leading_vertex_count(std::span<const uint8_t> connectivity) {
  core::ByteReader r(connectivity);
  const uint64_t nv = r.varint();
  if (!r.ok() || nv > 0xfffffffeull) return make_error(Error::kTruncated, "connectivity header truncated");
  return static_cast<uint32_t>(nv);
}

namespace {

// A stream in parts: the parts section, a connectivity and a geometry section per part, then
// at most a repair section.
Result<StreamLayout> parse_parts(Container c) {
  if (c.minor < 5) return make_error(Error::kCorrupt, "a stream in parts needs minor version 5");
  StreamLayout p;
  p.kind = c.kind, p.major = c.major, p.minor = c.minor;
  p.parts_section = c.sections[0].bytes;
  QZ_TRY_ASSIGN(count, chunks::stitch_part_count(p.parts_section));
  const size_t n = c.sections.size() - 1;
  p.repaired = n % 2 == 1;
  if (n / 2 != count) return make_error(Error::kCorrupt, "the part count does not match the sections");
  if (p.repaired && c.sections.back().id != uint8_t(SectionId::kRepair))
    return make_error(Error::kCorrupt, "expected a repair section after the parts");
  if (p.repaired) p.repair = c.sections.back().bytes;
  p.parts.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    const Section& a = c.sections[1 + 2 * i];
    const Section& b = c.sections[2 + 2 * i];
    if (a.id != uint8_t(SectionId::kConnectivity) || b.id != uint8_t(SectionId::kGeometry))
      return make_error(Error::kCorrupt, "expected a connectivity and a geometry section for part " + std::to_string(i + 1));
    QZ_TRY_ASSIGN(nv, leading_vertex_count(a.bytes));
    p.parts[i] = {a.bytes, b.bytes, nv};
  }
  p.container = std::move(c);
  return p;
}

Result<StreamLayout> parse_sections(Container c);

}  // namespace

Result<StreamLayout> parse_layout(std::span<const uint8_t> data, Checksum checksum) {
  QZ_TRY_ASSIGN(c, read_container(data, checksum));
  // A split section (welded input, FORMAT.md 15) ends a polygon stream: whole, in parts,
  // repaired or a face list.
  std::span<const uint8_t> splits;
  if (c.kind == StreamKind::kPolygon && c.sections.size() >= 3 && c.sections.back().id == uint8_t(SectionId::kSplits)) {
    splits = c.sections.back().bytes;
    c.sections.pop_back();
  }
  QZ_TRY_ASSIGN(p, parse_sections(std::move(c)));
  p.splits = splits;
  return p;
}

namespace {

Result<StreamLayout> parse_sections(Container c) {
  StreamLayout p;
  p.kind = c.kind, p.major = c.major, p.minor = c.minor;
  if (c.kind == StreamKind::kDelaunay2D) {
    if (c.sections.size() != 1 || c.sections[0].id != uint8_t(SectionId::kDelaunay2D))
      return make_error(Error::kCorrupt, "expected one delaunay2d section");
    p.connectivity = c.sections[0].bytes;
    p.container = std::move(c);
    return p;
  }
  const bool polygon = c.kind == StreamKind::kPolygon;
  if (polygon && !c.sections.empty() && c.sections[0].id == uint8_t(SectionId::kParts)) return parse_parts(std::move(c));
  if (polygon && !c.sections.empty() && c.sections[0].id == uint8_t(SectionId::kFaceList)) {
    // A face list and its geometry, nothing else (the faces are the input's own: no repair).
    if (c.sections.size() != 2 || c.sections[1].id != uint8_t(SectionId::kGeometry))
      return make_error(Error::kCorrupt, "expected a geometry section after the face list, and nothing else");
    p.connectivity = c.sections[0].bytes, p.geometry = c.sections[1].bytes;
    p.face_list = true;
    QZ_TRY_ASSIGN(nv, leading_vertex_count(p.connectivity));
    p.vertex_count = nv;
    p.container = std::move(c);
    return p;
  }
  // A repair section follows the geometry when the input was messy (never in the thesis's stream).
  const bool repaired = polygon && c.sections.size() == 3;
  if (c.sections.size() != 2u + repaired || c.sections[0].id != uint8_t(SectionId::kConnectivity) ||
      c.sections[1].id != uint8_t(SectionId::kGeometry) ||
      (repaired && c.sections[2].id != uint8_t(SectionId::kRepair)))
    return make_error(Error::kCorrupt, polygon ? "expected connectivity and geometry sections, then at most a repair section"
                                               : "expected a connectivity and a geometry section");
  p.connectivity = c.sections[0].bytes, p.geometry = c.sections[1].bytes;
  if (repaired) p.repair = c.sections[2].bytes;
  p.repaired = repaired;
  QZ_TRY_ASSIGN(nv, leading_vertex_count(p.connectivity));
  p.vertex_count = nv;
  if (c.kind == StreamKind::kThesis && p.geometry.size() != 12ull * p.vertex_count)
    return make_error(Error::kCorrupt, "geometry section size does not match the vertex count");
  p.container = std::move(c);
  return p;
}

}  // namespace

}  // namespace quadzip::stream
