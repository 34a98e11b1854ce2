#include "stream/mesh_decoder.h"

#include "chunks/chunked_decoder.h"

#include <optional>
#include <string>
#include <utility>

#include "connectivity/face_list.h"
#include "connectivity/wrap_and_zip.h"
#include "connectivity/thesis_stream.h"
#include "core/byte_io.h"
#include "core/status.h"
#include "geometry/manifold_check.h"
#include "geometry/topology.h"
#include "repair/splits.h"
#include "stream/optional_sections.h"

namespace quadzip::stream {
namespace {

// Decoded faces in conquest order: corners, and face offsets unless every face is a quad.
struct Faces {
  std::vector<uint32_t> corners, offsets;
  bool forward = false;  // from the forward decoder, whose checks leave only these edges open
  std::vector<std::pair<uint32_t, uint32_t>> unverified_edges;
  bool soup = false;  // a face list: any faces at all, nothing to check
  size_t count() const { return offsets.empty() ? corners.size() / 4 : offsets.size() - 1; }
};

Result<Faces> decode_faces(const StreamLayout& p, DecodeFacts* facts) {
  if (p.kind == StreamKind::kThesis) {
    QZ_TRY_ASSIGN(code, conn::read_thesis_stream(p.connectivity));
    QZ_TRY_ASSIGN(quads, conn::decode_wrap_and_zip(code));
    if (facts) facts->thesis = std::move(code);
    return Faces{std::move(quads), {}, false, {}};
  }
  if (p.face_list) {
    QZ_TRY_ASSIGN(list, conn::decode_face_list(p.connectivity));
    return Faces{std::move(list.corners), std::move(list.offsets), false, {}, true};
  }
  QZ_TRY_ASSIGN(d, conn::decode_forward_connectivity(p.connectivity, facts ? &facts->cost : nullptr));
  return Faces{std::move(d.corners), std::move(d.offsets), true, std::move(d.unverified_edges)};
}

// The decoded faces must be an oriented 2-manifold with one fan per vertex
// (design/connectivity.md 8): checked in full after Wrap&Zip (format 1); after the forward
// decoder, which guarantees the rest itself, only where it created an edge between old vertices.
std::optional<std::string> check_decoded(const Faces& f, const geom::Topology& topo) {
  if (f.soup) return std::nullopt;
  return f.forward ? geom::check_edges(topo, f.unverified_edges) : geom::check_manifold(topo);
}

// The decoder's topology; on large meshes with only the corner lists its final check and the
// geometry section read: the forward decoder's check needs complete lists at the first vertex
// of each listed pair, the predictor its own (topology.h); Wrap&Zip's full check and mirror
// copies need all.
geom::Topology decoder_topology(const StreamLayout& p, const Faces& f) {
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

}  // namespace

Result<Mesh> decode_polygon_mesh(const StreamLayout& p, DecodeFacts* facts) {
  QZ_TRY_ASSIGN(faces, decode_faces(p, facts));
  Mesh m;
  {
    const geom::Topology topo = decoder_topology(p, faces);
    if (auto bad = check_decoded(faces, topo))
      return make_error(Error::kCorrupt, "decoded mesh is not a manifold: " + *bad);
    std::vector<std::pair<uint32_t, uint32_t>>().swap(faces.unverified_edges);  // checked: freed
    if (p.kind == StreamKind::kThesis) {
      m.positions.resize(3ull * p.vertex_count);
      core::ByteReader g(p.geometry);
      for (float& x : m.positions) x = g.f32();
    } else {
      QZ_TRY_ASSIGN(positions, geom::decode_geometry(p.geometry, topo, facts ? &facts->geometry : nullptr));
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
    if (auto s = repair::apply_edits(p.repair, m, facts ? &facts->edits : nullptr)) return *s;
  return m;
}

Result<Mesh> decode_layout(const StreamLayout& layout, DecodeFacts* facts, unsigned threads) {
  std::optional<Mesh> mesh;
  if (!layout.parts.empty()) {
    QZ_TRY_ASSIGN(chunked, chunks::decode_parts(layout, facts, threads));
    if (layout.repaired)
      if (auto s = repair::apply_edits(layout.repair, chunked, facts ? &facts->edits : nullptr)) return *s;
    mesh = std::move(chunked);
  } else if (layout.kind == StreamKind::kDelaunay2D) {
    QZ_TRY_ASSIGN(planar, planar::decode_planar(layout.connectivity, facts ? &facts->planar : nullptr));
    mesh = std::move(planar);
  } else {
    QZ_TRY_ASSIGN(polygon, decode_polygon_mesh(layout, facts));
    mesh = std::move(polygon);
  }
  if (!layout.splits.empty())
    if (auto s = repair::apply_splits(layout.splits, *mesh, facts ? &facts->split_copies : nullptr)) return *s;
  if (auto s = decode_optional_sections(layout.container, *mesh)) return *s;
  return std::move(*mesh);
}

}  // namespace quadzip::stream
