// quadzip::PartEncoder: a chunked stream from parts the caller cuts (chunks/part_coder.h does
// the coding, as for the regions chunked_encoder.cpp grows). The parts are held until
// `threads` of them wait, then coded at once; the last is held to the end, since the vertices
// no face uses go with it.
#include <algorithm>
#include <atomic>
#include <string>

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
// Parts coded at once, per thread.
constexpr size_t kBatch = 4;

// One part's faces as added, input vertex ids.
struct HeldPart {
  std::vector<uint32_t> offsets, corners;
  uint32_t index = 0;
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
  std::vector<HeldPart> held;   // added, not yet coded, in order
  std::vector<std::vector<uint32_t>> scratch;  // per coding thread: input vertex -> local id
  std::optional<chunks::PartAssembler> assembled;
  uint32_t parts = 0;
  uint64_t faces = 0;
  bool finished = false, report_orders = false;

  std::optional<Status> fail_at(Error code, uint64_t face, std::string message) {
    Status e = make_error(code, std::move(message));
    e.face = int64_t(face);
    return fail(std::move(e));
  }

  std::optional<Status> fail(Status s) {
    if (!error) error = std::move(s);
    return error;
  }

  // Codes held parts [0, n) at once (the one holding the isolated vertices last) and puts them
  // into the stream in order.
  std::optional<Status> code_held(size_t n, std::span<const uint32_t> isolated) {
    const chunks::PartRules rules{options, params, box, tables};
    std::vector<chunks::CodedPart> coded(n);
    const unsigned threads = unsigned(std::min<size_t>(scratch.size(), n));
    std::atomic<size_t> next{0}, slots{0};
    auto work = [&] {
      std::vector<uint32_t>& local_of = scratch[slots.fetch_add(1)];
      if (local_of.empty()) local_of.assign(vertex_count, kNone);
      for (size_t i; (i = next.fetch_add(1)) < n;) {
        const HeldPart& h = held[i];
        const bool last = !isolated.empty() && i + 1 == n;
        coded[i] = chunks::code_part(
            chunks::build_part(
                h.offsets.size() - 1,
                [&](size_t f) {
                  return std::span<const uint32_t>(h.corners.data() + h.offsets[f], h.offsets[f + 1] - h.offsets[f]);
                },
                [&](uint32_t v) { return owner[v] == h.index; }, positions,
                last ? isolated : std::span<const uint32_t>(), local_of),
            rules);
      }
    };
    {
      core::ThreadGroup pool(threads - 1, work);
      work();
    }
    for (size_t i = 0; i < n; ++i) {
      if (coded[i].error) {
        Status s = *coded[i].error;
        s.message = "part " + std::to_string(held[i].index + 1) + ": " + s.message;
        s.face = -1;  // a face of the part, not of the mesh
        return fail(std::move(s));
      }
      assembled->add(coded[i], uint32_t(held[i].first_face), {});
      if (options.on_part) options.on_part(held[i].index + 1, 0);
    }
    held.erase(held.begin(), held.begin() + long(n));
    return std::nullopt;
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
}

PartEncoder::~PartEncoder() = default;

std::optional<Status> PartEncoder::add(std::span<const uint32_t> face_offsets, std::span<const uint32_t> corners) {
  State& s = *state_;
  if (s.error) return s.error;
  if (s.finished) return s.fail(make_error(Error::kInvalidArgument, "add() after finish()"));
  if (face_offsets.size() < 2 || face_offsets.front() != 0 || face_offsets.back() != corners.size())
    return s.fail(make_error(Error::kInvalidArgument, "part " + std::to_string(s.parts + 1) +
                                                          ": face offsets do not cover its corners (or no faces)"));
  const uint32_t index = s.parts;
  for (size_t f = 0; f + 1 < face_offsets.size(); ++f) {
    if (face_offsets[f + 1] > corners.size() || face_offsets[f + 1] < face_offsets[f])
      return s.fail(make_error(Error::kInvalidArgument, "part " + std::to_string(s.parts + 1) + ": face offsets decrease"));
    if (face_offsets[f + 1] - face_offsets[f] < 3)
      return s.fail_at(Error::kDegenerateFace, s.faces + f,
                       "face " + std::to_string(s.faces + f + 1) + " has fewer than 3 corners");
    for (uint32_t i = face_offsets[f]; i < face_offsets[f + 1]; ++i) {
      const uint32_t v = corners[i];
      if (v >= s.vertex_count)
        return s.fail_at(Error::kBadIndex, s.faces + f,
                         "face " + std::to_string(s.faces + f + 1) + " references vertex " + std::to_string(v + 1) +
                             " but the mesh has " + std::to_string(s.vertex_count) + " vertices");
      if (s.owner[v] == kNone) s.owner[v] = index;
    }
  }
  s.held.push_back({std::vector<uint32_t>(face_offsets.begin(), face_offsets.end()),
                    std::vector<uint32_t>(corners.begin(), corners.end()), index, s.faces});
  s.faces += face_offsets.size() - 1;
  ++s.parts;
  // Every held part but the last is final: code them once there are kBatch per thread (the
  // threads take them in turn, so that a slow part does not leave the others idle).
  if (s.held.size() > kBatch * s.scratch.size()) return s.code_held(s.held.size() - 1, {});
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
  // (the vertices no face uses go to the last part, which is always still held here)
  if (auto e = s.code_held(s.held.size(), isolated)) return *e;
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
