#include "chunks/chunked_encoder.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>

#include "chunks/in_order.h"
#include "chunks/part_coder.h"
#include "chunks/partition.h"
#include "chunks/stitch.h"
#include "connectivity/edge_table.h"
#include "core/parallel.h"
#include "core/status.h"

namespace quadzip::chunks {

bool wants_parts(const Mesh& mesh, const EncodeOptions& options) {
  return options.method == Method::kPolygon && options.format == kFormatMajor && options.part_faces > 0 &&
         mesh.face_count() > 2 * uint64_t{options.part_faces};
}

Result<stream::PolygonCode> code_chunked(const Mesh& mesh, const EncodeOptions& options,
                                         const stream::PolygonParams& params) {
  // The parts share one quantization grid (so that a copy and its vertex agree): the whole
  // mesh's box, which the mirror test uses too.
  const geom::GridBox box = geom::grid_box(mesh.positions, options.threads);
  // Mirror copies find their partners anywhere in the mesh: a symmetric mesh is coded whole.
  // Decided before any part is coded (a few ms at 1M vertices): found by a thread beside the
  // parts, the refusal came after most of them were coded, and a 100k-quad symmetric mesh
  // took 1.7x its whole encode.
  if (geom::looks_mirror_symmetric(mesh.positions, box, options.threads))
    return make_error(Error::kInvalidArgument, "mirror-symmetric: coded as one mesh");
  RegionGrower cut(mesh, options.part_faces, options.threads);
  if (!cut.ok()) return make_error(Error::kInvalidArgument, "a corner names no vertex");
  const uint32_t nv = uint32_t(mesh.vertex_count());
  // And one residual coding rule, the whole mesh's.
  const geom::TableUse tables = stream::residual_tables_for(options, nv);

  const PartRules rules{options, params, box, tables};
  // last: the final region (published with the grower finished), which holds the isolated vertices.
  // local_of: the calling thread's scratch (input vertex -> local id, kNoLocal between parts).
  auto code_region = [&](uint32_t p, bool last, std::vector<uint32_t>& local_of, CodedPart& out) {
    const std::span<const uint32_t> faces = cut.faces(p);
    out = code_part(build_part(
                        faces.size(), [&](size_t i) { return mesh.face(faces[i]); },
                        [&](uint32_t v) { return cut.owner(v) == p; }, mesh.positions,
                        last ? std::span<const uint32_t>(cut.isolated()) : std::span<const uint32_t>(), local_of),
                    rules);
  };
  // Every region but the last has part_faces faces: their count is known before they grow.
  const uint64_t most = std::max<uint64_t>(1, (mesh.face_count() + options.part_faces - 1) / options.part_faces);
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
  // Parts go into the stream as they come, in order, from when the check is done (its memory
  // goes first), up to the first that failed (in the parts' order, whichever thread found it).
  InOrder<CodedPart> in_order(/*open=*/false);
  std::optional<PartAssembler> assembled;  // made by the first take
  std::optional<Status> failed;
  auto take = [&](uint32_t q, CodedPart& c) {
    if (c.error) {
      failed = std::move(c.error);
      return false;
    }
    if (!assembled) assembled.emplace(nv, true, params.want_positions);
    assembled->add(c, 0, cut.faces(q));
    return true;
  };
  auto work = [&] {
    if (!check_taken.exchange(true)) {
      auto table = conn::build_edge_table(mesh, /*borrow=*/true);
      if (!table.ok()) check = table.status();
      refused = check.has_value();
      if (!refused) in_order.open(take);
    }
    std::vector<uint32_t> local_of;
    for (;;) {
      if (refused || in_order.stopped()) return;
      const uint32_t p = next.fetch_add(1);
      bool last;
      {
        std::unique_lock<std::mutex> lock(published_mutex);
        published_cv.wait(lock, [&] { return published > p || finished; });
        if (p >= published) return;
        last = finished && p + 1 == published;
      }
      if (local_of.empty()) local_of.assign(nv, kNoLocal);
      CodedPart coded;
      code_region(p, last, local_of, coded);
      in_order.ready(p, std::move(coded), take);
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
  if (failed) return *failed;
  if (in_order.taken() != cut.count()) return make_error(Error::kInvalidArgument, "a part was not coded");
  if (!assembled) assembled.emplace(nv, true, params.want_positions);
  return assembled->finish();
}

}  // namespace quadzip::chunks
