// quadzip::PartEncoder: a chunked stream from parts the caller cuts (chunks/part_coder.h does
// the coding, as for the regions chunked_encoder.cpp grows). A pipeline: while the caller
// reads and adds parts, threads of the encoder's own code those known final (every part but
// the last added: the vertices no face uses go with the last one, known at finish()), and
// the coded parts go into the stream in order as they come.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>

#include "chunks/in_order.h"
#include "chunks/part_coder.h"
#include "core/parallel.h"
#include "core/status.h"
#include "geometry/geometry_codec.h"
#include "quadzip/quadzip.h"
#include "stream/container.h"
#include "stream/polygon_encoder.h"

namespace quadzip {

namespace {
constexpr uint32_t kNone = chunks::kNoLocal;
// Final parts waiting for a thread, per thread, before the caller codes one itself (so that
// the parts held stay few, and the caller's core works when it reads faster than they code).
constexpr size_t kWaitingPerThread = 2;

// One part's faces as added, input vertex ids.
struct HeldPart {
  std::vector<uint32_t> offsets, corners;
  uint32_t index = 0;
  uint64_t first_face = 0;
};

struct CodedInOrder {
  chunks::CodedPart coded;
  uint64_t first_face = 0;
};
}  // namespace

struct PartEncoder::State {
  std::span<const float> positions;
  EncodeOptions options;
  uint32_t vertex_count = 0;
  std::optional<Status> error;  // the first one, returned by every later call
  stream::PolygonParams params;
  geom::GridBox box;
  geom::TableUse tables = geom::TableUse::kNo;
  std::vector<uint32_t> owner;  // per input vertex: the first part with a face on it, or kNone
  std::optional<HeldPart> last;  // the part added last (the caller's)
  std::vector<std::vector<uint32_t>> scratch;  // per coding thread, [0] the caller's: input vertex -> local id
  std::atomic<size_t> next_scratch{1};
  std::optional<chunks::PartAssembler> assembled;
  uint32_t parts = 0;
  uint64_t faces = 0;
  bool finished = false, report_orders = false;
  // The pipeline, under `mutex`: final parts waiting for a thread, in order; how many parts
  // were released to be coded, and how many are in the stream; the first part in order that
  // failed. The coded parts go into the stream through `in_order`.
  std::mutex mutex;
  std::condition_variable wake, placed;  // a part waits (or stop); parts went into the stream
  std::deque<HeldPart> waiting;
  uint32_t released = 0, in_stream = 0;
  bool stop = false;
  std::optional<Status> part_error;
  chunks::InOrder<CodedInOrder> in_order;
  std::optional<core::ThreadGroup> workers;  // last: stopped first

  ~State() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stop = true;
      waiting.clear();
    }
    wake.notify_all();
    workers.reset();
  }

  std::optional<Status> fail(Status s) {
    if (!error) error = std::move(s);
    return error;
  }

  void start_workers() {
    const size_t threads = scratch.size();
    if (threads > 1) workers.emplace(threads - 1, [this] { work(); });
  }

  void work() {
    std::vector<uint32_t>& local_of = scratch[next_scratch.fetch_add(1)];
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      wake.wait(lock, [&] { return stop || !waiting.empty(); });
      if (waiting.empty()) return;
      HeldPart h = std::move(waiting.front());
      waiting.pop_front();
      lock.unlock();
      code_and_place(h, {}, local_of);
      lock.lock();
    }
  }

  // Codes part h, then puts it and the coded parts after it into the stream in order (unless
  // another thread is doing that), up to a part that failed.
  void code_and_place(const HeldPart& h, std::span<const uint32_t> isolated, std::vector<uint32_t>& local_of) {
    if (local_of.empty()) local_of.assign(vertex_count, kNone);
    CodedInOrder c;
    c.first_face = h.first_face;
    c.coded = chunks::code_part(
        chunks::build_part(
            h.offsets.size() - 1,
            [&](size_t f) {
              return std::span<const uint32_t>(h.corners.data() + h.offsets[f], h.offsets[f + 1] - h.offsets[f]);
            },
            [&](uint32_t v) { return owner[v] == h.index; }, positions, isolated, local_of),
        chunks::PartRules{options, params, box, tables});
    in_order.ready(h.index, std::move(c), [&](uint32_t q, CodedInOrder& next) {
      if (next.coded.error) {
        Status e = *next.coded.error;
        e.message = "part " + std::to_string(q + 1) + ": " + e.message;
        e.face = -1;  // a face of the part, not of the mesh
        std::lock_guard<std::mutex> lock(mutex);
        part_error = std::move(e);
        waiting.clear();  // nothing after it is needed
        placed.notify_all();
        return false;
      }
      assembled->add(next.coded, uint32_t(next.first_face), {});
      if (options.on_part) options.on_part(q + 1, 0);
      std::lock_guard<std::mutex> lock(mutex);
      ++in_stream;
      placed.notify_all();
      return true;
    });
  }

  // Part p is final: to a thread, or coded by the caller when enough wait (or no thread does).
  void release(HeldPart p) {
    std::unique_lock<std::mutex> lock(mutex);
    if (part_error) return;
    ++released;
    waiting.push_back(std::move(p));
    if (workers && waiting.size() <= kWaitingPerThread * (scratch.size() - 1)) {
      wake.notify_one();
      return;
    }
    code_first_waiting(lock);
  }

  // The caller codes the first waiting part (lock held on entry, released on return).
  void code_first_waiting(std::unique_lock<std::mutex>& lock) {
    HeldPart h = std::move(waiting.front());
    waiting.pop_front();
    lock.unlock();
    code_and_place(h, {}, scratch[0]);
  }

  // Every released part coded, the caller helping; then the first failing one, if any.
  std::optional<Status> drain() {
    std::unique_lock<std::mutex> lock(mutex);
    while (!waiting.empty() && !part_error) {
      code_first_waiting(lock);
      lock.lock();
    }
    placed.wait(lock, [&] { return part_error || in_stream == released; });
    return part_error;
  }

  std::optional<Status> part_error_now() {
    std::lock_guard<std::mutex> lock(mutex);
    return part_error;
  }
};

PartEncoder::PartEncoder(std::span<const float> positions, const EncodeOptions& options, bool report_orders)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.positions = positions, s.options = options;
  if (positions.size() % 3 || positions.size() / 3 >= kNone) {
    s.fail(make_error(Error::kInvalidArgument, "positions not xyz, or too many vertices for 32-bit ids"));
    return;
  }
  if (options.method != Method::kPolygon || options.format != kFormatMajor || options.quantization_bits > 30) {
    s.fail(make_error(Error::kInvalidArgument, "part by part: the polygon method, format " +
                                                   std::to_string(kFormatMajor) + ", at most 30 bits"));
    return;
  }
  s.vertex_count = uint32_t(positions.size() / 3);
  if (auto e = stream::check_quantizable_positions(positions, options)) {
    s.fail(std::move(*e));
    return;
  }
  s.box = geom::grid_box(positions, options.threads);
  // Mirror copies find their partners anywhere in the mesh: encode() codes such a mesh whole.
  if (geom::looks_mirror_symmetric(positions, s.box, options.threads)) {
    s.fail(make_error(Error::kInvalidArgument, "mirror-symmetric: coded smaller as one mesh (encode() it)"));
    return;
  }
  s.tables = stream::residual_tables_for(options, s.vertex_count);
  s.owner.assign(s.vertex_count, kNone);
  s.scratch.resize(core::thread_count(options.threads));
  s.assembled.emplace(s.vertex_count, report_orders, false);
  s.report_orders = report_orders;
  s.start_workers();
}

PartEncoder::~PartEncoder() = default;

std::optional<Status> PartEncoder::add(std::span<const uint32_t> face_offsets, std::span<const uint32_t> corners) {
  State& s = *state_;
  if (s.error) return s.error;
  if (s.finished) return s.fail(make_error(Error::kInvalidArgument, "add() after finish()"));
  if (auto e = s.part_error_now()) return s.fail(std::move(*e));
  // A part refused here is reported unless an earlier one failed to code: the first error in
  // the parts' order, whichever thread found it first.
  auto refuse = [&](Status bad) {
    if (auto earlier = s.drain()) return s.fail(std::move(*earlier));
    return s.fail(std::move(bad));
  };
  auto refuse_at = [&](Error code, uint64_t face, std::string message) {
    Status e = make_error(code, std::move(message));
    e.face = int64_t(face);
    return refuse(std::move(e));
  };
  if (face_offsets.size() < 2 || face_offsets.front() != 0 || face_offsets.back() != corners.size())
    return refuse(make_error(Error::kInvalidArgument, "part " + std::to_string(s.parts + 1) +
                                                          ": face offsets do not cover its corners (or no faces)"));
  const uint32_t index = s.parts;
  for (size_t f = 0; f + 1 < face_offsets.size(); ++f) {
    if (face_offsets[f + 1] > corners.size() || face_offsets[f + 1] < face_offsets[f])
      return refuse(make_error(Error::kInvalidArgument, "part " + std::to_string(s.parts + 1) + ": face offsets decrease"));
    if (face_offsets[f + 1] - face_offsets[f] < 3)
      return refuse_at(Error::kDegenerateFace, s.faces + f,
                       "face " + std::to_string(s.faces + f + 1) + " has fewer than 3 corners");
    for (uint32_t i = face_offsets[f]; i < face_offsets[f + 1]; ++i) {
      const uint32_t v = corners[i];
      if (v >= s.vertex_count)
        return refuse_at(Error::kBadIndex, s.faces + f,
                         "face " + std::to_string(s.faces + f + 1) + " references vertex " + std::to_string(v + 1) +
                             " but the mesh has " + std::to_string(s.vertex_count) + " vertices");
      // (the threads read the owners of earlier parts' vertices only, all set before)
      if (s.owner[v] == kNone) s.owner[v] = index;
    }
  }
  // The part before this one is final now.
  if (s.last) s.release(std::move(*s.last));
  s.last = HeldPart{std::vector<uint32_t>(face_offsets.begin(), face_offsets.end()),
                    std::vector<uint32_t>(corners.begin(), corners.end()), index, s.faces};
  s.faces += face_offsets.size() - 1;
  ++s.parts;
  return std::nullopt;
}

Result<std::vector<uint8_t>> PartEncoder::finish(EncodeReport* report) {
  State& s = *state_;
  if (s.error) return *s.error;
  if (s.finished) return *s.fail(make_error(Error::kInvalidArgument, "finish() twice"));
  s.finished = true;
  if (s.parts < 2) return *s.fail(make_error(Error::kInvalidArgument, "fewer than two parts: encode() the mesh"));
  std::vector<uint32_t> isolated;
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    if (s.owner[v] == kNone) isolated.push_back(v);
  // The last part takes the vertices no face uses.
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    ++s.released;
  }
  s.code_and_place(*s.last, isolated, s.scratch[0]);
  s.last.reset();
  if (auto e = s.drain()) return *s.fail(std::move(*e));
  std::vector<uint32_t>().swap(s.owner);
  stream::PolygonCode code = s.assembled->finish();
  std::vector<uint8_t> out = write_container(code.views(), kFormatMajor, code.minor);
  if (report) {
    *report = EncodeReport{};
    report->bytes_total = out.size();
    report->bytes_connectivity = code.bytes_connectivity;
    report->bytes_geometry = code.bytes_geometry;
    report->bytes_container = out.size() - code.bytes_connectivity - code.bytes_geometry;
    report->format = kFormatMajor;
    report->parts = code.parts;
    report->geometry_mode = uint32_t(code.choice.mode);
    report->decimals = code.choice.decimals;
    report->max_error = code.choice.max_error;
    if (s.report_orders) {
      report->vertex_order = std::move(code.order.vertex_order);
      report->face_order = std::move(code.order.face_order);
    }
  }
  return out;
}

}  // namespace quadzip
