#include "chunks/chunked_encoder.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>

#include "chunks/partition.h"
#include "chunks/stitch.h"
#include "connectivity/edge_table.h"
#include "core/parallel.h"
#include "core/poles.h"
#include "core/status.h"

namespace quadzip::chunks {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

// One part as the polygon coder takes it: its own vertices (the ones it owns first, then
// copies), and per local vertex the input vertex it is.
struct PartMesh {
  Mesh mesh;
  std::vector<uint32_t> input;  // local vertex -> input vertex
  uint32_t owned = 0;           // local vertices below this are owned, the rest are copies
};

// Splits every local vertex whose faces form several fans (the part's border pinches there)
// into one vertex per fan: the codec takes manifold parts only. The extra fans get new local
// vertices, copies of the same input vertex.
void split_fans(PartMesh& part) {
  Mesh& m = part.mesh;
  const uint32_t nv = uint32_t(part.input.size());
  std::vector<uint32_t> start(nv + 2, 0), corner;
  for (uint32_t v : m.face_indices) ++start[v + 2];
  for (size_t v = 2; v < start.size(); ++v) start[v] += start[v - 1];
  corner.resize(m.face_indices.size());
  for (uint32_t f = 0; f < m.face_count(); ++f)
    for (uint32_t i = m.face_offsets[f]; i < m.face_offsets[f + 1]; ++i) corner[start[m.face_indices[i] + 1]++] = i;
  std::vector<uint32_t> face_of(m.face_indices.size());
  for (uint32_t f = 0; f < m.face_count(); ++f)
    for (uint32_t i = m.face_offsets[f]; i < m.face_offsets[f + 1]; ++i) face_of[i] = f;
  auto neighbours = [&](uint32_t c, uint32_t out[2]) {
    const uint32_t f = face_of[c], b = m.face_offsets[f], k = m.face_offsets[f + 1] - b;
    out[0] = m.face_indices[b + (c - b + k - 1) % k];
    out[1] = m.face_indices[b + (c - b + 1) % k];
  };
  std::vector<uint32_t> fan, fresh;  // union-find over one vertex's corners; a fan's new vertex
  std::vector<std::pair<uint32_t, uint32_t>> by_neighbour;  // (neighbour, corner), at a pole
  for (uint32_t v = 0; v < nv; ++v) {
    const uint32_t b = start[v], n = start[v + 1] - b;
    if (n < 2) continue;
    fan.resize(n);
    for (uint32_t i = 0; i < n; ++i) fan[i] = i;
    auto root = [&](uint32_t i) {
      while (fan[i] != i) i = fan[i] = fan[fan[i]];
      return i;
    };
    // Two corners are in one fan if they share a neighbour (an edge at v).
    if (n <= core::kPoleEntries) {
      for (uint32_t i = 0; i < n; ++i) {
        uint32_t a[2];
        neighbours(corner[b + i], a);
        for (uint32_t j = i + 1; j < n; ++j) {
          uint32_t c[2];
          neighbours(corner[b + j], c);
          if (a[0] == c[0] || a[0] == c[1] || a[1] == c[0] || a[1] == c[1]) fan[root(j)] = root(i);
        }
      }
    } else {  // a pole: its corners by neighbour, sorted (pairs of corners took 8 s at a 200k-fan)
      by_neighbour.clear();
      for (uint32_t i = 0; i < n; ++i) {
        uint32_t a[2];
        neighbours(corner[b + i], a);
        by_neighbour.push_back({a[0], i}), by_neighbour.push_back({a[1], i});
      }
      std::sort(by_neighbour.begin(), by_neighbour.end());
      for (size_t k = 1; k < by_neighbour.size(); ++k)
        if (by_neighbour[k].first == by_neighbour[k - 1].first) {
          const uint32_t x = root(by_neighbour[k - 1].second), y = root(by_neighbour[k].second);
          fan[std::max(x, y)] = std::min(x, y);
        }
    }
    // The fan of the first corner keeps v; each other fan gets a new vertex, in the order of
    // their first corners.
    fresh.assign(n, kNone);  // per fan root: its new vertex
    const uint32_t first_fan = root(0);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t r = root(i);
      if (r == first_fan) continue;
      if (fresh[r] == kNone) {
        fresh[r] = uint32_t(part.input.size());
        part.input.push_back(part.input[v]);
        for (int k = 0; k < 3; ++k) m.positions.push_back(m.positions[3 * size_t{v} + k]);
      }
      m.face_indices[corner[b + i]] = fresh[r];
    }
  }
}

// isolated: the vertices no face uses, which the last part holds.
PartMesh build_part(const Mesh& mesh, const RegionGrower& cut, uint32_t p, std::span<const uint32_t> isolated,
                    std::vector<uint32_t>& local_of) {
  PartMesh part;
  const std::span<const uint32_t> faces = cut.faces(p);
  auto add = [&](uint32_t v) {
    local_of[v] = uint32_t(part.input.size());
    part.input.push_back(v);
  };
  for (uint32_t f : faces)
    for (uint32_t v : mesh.face(f))
      if (local_of[v] == kNone && cut.owner(v) == p) add(v);
  for (uint32_t v : isolated) add(v);
  part.owned = uint32_t(part.input.size());
  Mesh& m = part.mesh;
  m.face_offsets.reserve(faces.size() + 1);
  m.face_offsets.push_back(0);
  for (uint32_t f : faces) {
    for (uint32_t v : mesh.face(f)) {
      if (local_of[v] == kNone) add(v);
      m.face_indices.push_back(local_of[v]);
    }
    m.face_offsets.push_back(uint32_t(m.face_indices.size()));
  }
  for (uint32_t v : part.input) local_of[v] = kNone;  // the scratch is clean for the next part
  m.positions.resize(3 * part.input.size());
  for (size_t i = 0; i < part.input.size(); ++i)
    for (int k = 0; k < 3; ++k) m.positions[3 * i + k] = mesh.positions[3 * size_t{part.input[i]} + k];
  split_fans(part);
  return part;
}

struct CodedPart {
  std::optional<Status> error;
  stream::PolygonCode code;
  std::vector<uint32_t> input;  // local vertex -> input vertex
  uint32_t owned = 0;
};

}  // namespace

bool wants_parts(const Mesh& mesh, const EncodeOptions& options) {
  return options.method == Method::kPolygon && options.format == kFormatMajor && options.part_faces > 0 &&
         mesh.face_count() > 2 * uint64_t{options.part_faces};
}

Result<stream::PolygonCode> code_chunked(const Mesh& mesh, const EncodeOptions& options,
                                         const stream::PolygonParams& params) {
  // Mirror copies find their partners anywhere in the mesh: a symmetric mesh is coded whole.
  // Decided before any part is coded (a few ms at 1M vertices): found by a thread beside the
  // parts, the refusal came after most of them were coded, and a 100k-quad symmetric mesh
  // took 1.7x its whole encode.
  if (geom::looks_mirror_symmetric(mesh.positions, options.threads))
    return make_error(Error::kInvalidArgument, "mirror-symmetric: coded as one mesh");
  RegionGrower cut(mesh, options.part_faces, options.threads);
  if (!cut.ok()) return make_error(Error::kInvalidArgument, "a corner names no vertex");
  const uint32_t nv = uint32_t(mesh.vertex_count());
  // The parts share one quantization grid (so that a copy and its vertex agree) and one
  // residual coding rule: the whole mesh's.
  const geom::GridBox box = geom::grid_box(mesh.positions);
  const geom::TableUse tables = stream::residual_tables_for(options, nv);

  // last: the final region (published with the grower finished), which holds the isolated vertices.
  // local_of: the calling thread's scratch (input vertex -> local id, kNone between parts).
  auto code_part = [&](uint32_t p, bool last, std::vector<uint32_t>& local_of, CodedPart& out) {
    PartMesh part = build_part(mesh, cut, p, last ? std::span<const uint32_t>(cut.isolated()) : std::span<const uint32_t>(),
                               local_of);
    // Border copies are dropped by the decoder. Quantized, they are coded at their true
    // positions (on the shared grid they decode exactly as their vertex does): at their
    // predictions they would cost nothing, but their neighbours would predict from garbage,
    // which cost more on every irregular mesh we tried, and coding both ways doubles the
    // geometry's encode for 0.06 %. Lossless, a true position costs a float residual, and both
    // ways pay (1-1.5 % on the corpus scans in parts; docs/JOURNAL.md): the geometry coder
    // keeps the smaller, as for a repaired mesh's copies.
    const bool drop_copies = options.quantization_bits == 0;
    std::vector<uint8_t> droppable;
    if (!params.droppable.empty() || drop_copies) {
      droppable.resize(part.input.size());
      for (size_t i = 0; i < droppable.size(); ++i)
        droppable[i] = (drop_copies && i >= part.owned) || (!params.droppable.empty() && params.droppable[part.input[i]]);
    }
    stream::PolygonParams pp;
    pp.want_cost = params.want_cost;
    pp.want_positions = params.want_positions;
    pp.droppable = droppable;
    pp.box = options.quantization_bits ? &box : nullptr;
    pp.tables = tables;
    auto code = stream::code_polygon(part.mesh, options, pp);
    if (!code.ok()) {
      out.error = code.status();
    } else if (code.value().format != kFormatMajor) {
      out.error = make_error(Error::kInvalidArgument, "a part needs the thesis's stream");
    } else {
      out.code = std::move(code).value();
      out.input = std::move(part.input);
      out.owned = part.owned;
    }
  };
  // Every region but the last has part_faces faces: their count is known before they grow.
  const uint64_t most = std::max<uint64_t>(1, (mesh.face_count() + options.part_faces - 1) / options.part_faces);
  std::vector<CodedPart> coded(most);
  // The calling thread grows the regions, publishing each, then codes parts too; the others
  // code each part as soon as its region is out.
  std::mutex published_mutex;
  std::condition_variable published_cv;
  uint32_t published = 0;
  bool finished = false;
  std::atomic<uint32_t> next{0};
  // The parts take what the whole mesh takes and no more: a mesh the strict coder refuses
  // (messy input) is refused here too, so that it is repaired, or named, as a whole. One
  // thread checks while the others code.
  std::atomic<bool> check_taken{false}, refused{false};
  std::mutex progress_mutex;  // on_part: one call at a time
  uint32_t parts_coded = 0;
  std::optional<Status> check;
  auto work = [&] {
    if (!check_taken.exchange(true)) {
      auto table = conn::build_edge_table(mesh, /*borrow=*/true);
      if (!table.ok()) check = table.status();
      refused = check.has_value();
    }
    std::vector<uint32_t> local_of;
    for (;;) {
      if (refused) return;
      const uint32_t p = next.fetch_add(1);
      bool last;
      {
        std::unique_lock<std::mutex> lock(published_mutex);
        published_cv.wait(lock, [&] { return published > p || finished; });
        if (p >= published) return;
        last = finished && p + 1 == published;
      }
      if (local_of.empty()) local_of.assign(nv, kNone);
      code_part(p, last, local_of, coded[p]);
      if (options.on_part) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.on_part(++parts_coded, uint32_t(most));
      }
    }
  };
  {
    core::ThreadGroup pool(std::min<uint64_t>(core::thread_count(options.threads), most) - 1, work);
    while (!refused && cut.grow()) {
      std::lock_guard<std::mutex> lock(published_mutex);
      published = cut.count(), finished = cut.finished();
      published_cv.notify_all();
    }
    {
      std::lock_guard<std::mutex> lock(published_mutex);
      finished = true;
      published_cv.notify_all();
    }
    work();
  }
  if (check) return *check;
  const uint32_t parts = cut.count();
  coded.resize(parts);
  for (const CodedPart& c : coded)
    if (c.error) return *c.error;

  // Global ids, part by part: the owned vertices in each part's decoded order, then the copies'
  // targets.
  stream::PolygonCode code;
  code.parts = parts;
  code.minor = 5;
  std::vector<uint32_t> global(nv, kNone);
  Stitch stitch;
  stitch.copies.resize(parts);
  code.order.vertex_order.reserve(nv);
  code.order.face_order.reserve(mesh.face_count());
  if (params.want_positions) code.decoded_positions.reserve(3 * size_t{nv});
  for (uint32_t p = 0; p < parts; ++p) {
    CodedPart& c = coded[p];
    const std::vector<uint32_t>& order = c.code.order.vertex_order;
    for (uint32_t d = 0; d < order.size(); ++d) {
      const uint32_t local = order[d];
      if (local >= c.owned) continue;
      global[c.input[local]] = uint32_t(code.order.vertex_order.size());
      code.order.vertex_order.push_back(c.input[local]);
      if (params.want_positions)
        code.decoded_positions.insert(code.decoded_positions.end(), c.code.decoded_positions.begin() + 3 * size_t{d},
                                      c.code.decoded_positions.begin() + 3 * size_t{d} + 3);
    }
    for (uint32_t d = 0; d < order.size(); ++d)
      if (order[d] >= c.owned) stitch.copies[p].push_back({d, global[c.input[order[d]]]});
    const std::span<const uint32_t> faces = cut.faces(p);
    for (auto [f, rot] : c.code.order.face_order) code.order.face_order.push_back({faces[f], rot});
    std::vector<uint32_t>().swap(c.input);
    std::vector<float>().swap(c.code.decoded_positions);
  }
  code.sections.push_back({SectionId::kParts, write_stitch(stitch)});
  code.bytes_connectivity = code.sections.back().bytes.size();
  code.choice = coded[0].code.choice;
  for (CodedPart& c : coded) {
    code.bytes_connectivity += c.code.bytes_connectivity;
    code.bytes_geometry += c.code.bytes_geometry;
    code.cost.opcodes += c.code.cost.opcodes, code.cost.holes += c.code.cost.holes, code.cost.aux += c.code.cost.aux;
    code.choice.max_error = std::max(code.choice.max_error, c.code.choice.max_error);
    code.choice.tables |= c.code.choice.tables;
    code.choice.plane_residuals |= c.code.choice.plane_residuals;
    code.minor = std::max(code.minor, c.code.minor);
    for (stream::OwnedSection& s : c.code.sections) code.sections.push_back(std::move(s));
  }
  return code;
}

}  // namespace quadzip::chunks
