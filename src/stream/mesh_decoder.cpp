#include "stream/mesh_decoder.h"

#include "chunks/chunked_decoder.h"

#include <algorithm>
#include <memory>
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
#include "geometry/traversal.h"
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
  std::vector<uint32_t> twins;  // the forward decoder's, for the traversal order
  size_t count() const { return offsets.empty() ? corners.size() / 4 : offsets.size() - 1; }
};

Result<Faces> decode_faces(const StreamLayout& p, DecodeFacts* facts) {
  if (p.kind == StreamKind::kThesis) {
    QZ_TRY_ASSIGN(code, conn::read_thesis_stream(p.connectivity));
    QZ_TRY_ASSIGN(quads, conn::decode_wrap_and_zip(code));
    if (facts) facts->thesis = std::move(code);
    return Faces{std::move(quads), {}, false, {}, false, {}};
  }
  if (p.face_list) {
    QZ_TRY_ASSIGN(list, conn::decode_face_list(p.connectivity));
    return Faces{std::move(list.corners), std::move(list.offsets), false, {}, true, {}};
  }
  // Triangle meshes' twins: the traversal order and the predictor read them (no search).
  QZ_TRY_ASSIGN(head, conn::read_forward_header(p.connectivity));
  const bool triangles = head.quad_count == 0 && head.polygon_corners == 3ull * head.polygon_count;
  QZ_TRY_ASSIGN(d, conn::decode_forward_connectivity(p.connectivity, facts ? &facts->cost : nullptr, triangles));
  return Faces{std::move(d.corners), std::move(d.offsets), true, std::move(d.unverified_edges), false,
               std::move(d.twins)};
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
  // Triangle meshes' positions come in the traversal's order (geometry/traversal.h): the
  // topology (and the check, on the same edges) over the corners relabelled by rank in it, in
  // place, and put back after. (Every array here is written in full: none is zeroed first.)
  // Only the referenced vertices move (the isolated ones, numbered after them, keep their
  // places), so nothing here is sized by the declared vertex count, which no data backs.
  std::unique_ptr<uint32_t[]> rank;
  std::vector<uint32_t> order;  // coding position -> decoder id, for the referenced vertices
  uint32_t referenced = 0;
  if (p.kind != StreamKind::kThesis && geom::in_traversal_order(p.geometry)) {
    if (!faces.forward || !geom::uses_traversal_order(faces.offsets))
      return make_error(Error::kCorrupt, "geometry in traversal order, but the faces are not a triangle mesh's conquest");
    for (uint32_t c : faces.corners) referenced = std::max(referenced, c + 1);
    order = geom::prediction_degree_order(referenced, faces.corners, faces.twins);
    rank.reset(new uint32_t[referenced]);
    for (uint32_t i = 0; i < referenced; ++i) rank[order[i]] = i;
    for (uint32_t& c : faces.corners) c = rank[c];
    for (auto& [a, b] : faces.unverified_edges) a = rank[a], b = rank[b];
  }
  {
    geom::Topology topo = decoder_topology(p, faces);
    if (geom::uses_traversal_order(faces.offsets)) topo.set_twins(faces.twins);
    if (auto bad = check_decoded(faces, topo))
      return make_error(Error::kCorrupt, "decoded mesh is not a manifold: " + *bad);
    std::vector<std::pair<uint32_t, uint32_t>>().swap(faces.unverified_edges);  // checked: freed
    if (p.kind == StreamKind::kThesis) {
      m.positions.resize(3ull * p.vertex_count);
      core::ByteReader g(p.geometry);
      for (float& x : m.positions) x = g.f32();
    } else {
      QZ_TRY_ASSIGN(positions, geom::decode_geometry(p.geometry, topo, facts ? &facts->geometry : nullptr));
      if (!rank) {
        m.positions = std::move(positions);
      } else if (positions.size() != 3ull * p.vertex_count) {
        return make_error(Error::kCorrupt, "geometry section does not match the vertex count");
      } else {
        m.positions.reserve(positions.size());
        for (uint32_t v = 0; v < referenced; ++v)
          m.positions.insert(m.positions.end(), positions.begin() + 3 * size_t{rank[v]},
                             positions.begin() + 3 * size_t{rank[v]} + 3);
        m.positions.insert(m.positions.end(), positions.begin() + 3 * size_t{referenced}, positions.end());
      }
    }
  }
  if (rank)  // the corners back to decoder ids
    for (uint32_t& c : faces.corners) c = order[c];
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
