#include "chunks/chunked_decoder.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>

#include "chunks/stitch.h"
#include "connectivity/forward_codec.h"
#include "core/parallel.h"
#include "core/status.h"

namespace quadzip::chunks {
namespace {

// A decoded part in global terms: its owned vertices' positions, its corners over global ids
// and its face sizes.
struct GlobalPart {
  std::vector<float> positions;
  std::vector<uint32_t> corners, offsets;  // offsets from 0
  stream::DecodeFacts facts;
};

Result<GlobalPart> decode_part(const stream::StreamLayout::Part& part, const std::vector<Copy>& copies,
                               uint64_t first_global, bool want_facts) {
  stream::StreamLayout one;
  one.kind = StreamKind::kPolygon;
  one.connectivity = part.connectivity, one.geometry = part.geometry;
  one.vertex_count = part.vertex_count;
  GlobalPart g;
  QZ_TRY_ASSIGN(mesh, stream::decode_polygon_mesh(one, want_facts ? &g.facts : nullptr));
  const uint32_t nv = part.vertex_count;
  // local -> global: owned vertices take the next ids in local order, copies their targets.
  std::vector<uint32_t> global(nv);
  g.positions.reserve(3 * (size_t{nv} - copies.size()));
  uint64_t next = first_global;
  size_t c = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    if (c < copies.size() && copies[c].local == v) {
      global[v] = copies[c++].target;
      continue;
    }
    global[v] = uint32_t(next++);
    g.positions.insert(g.positions.end(), mesh.positions.begin() + 3 * size_t{v}, mesh.positions.begin() + 3 * size_t{v} + 3);
  }
  std::vector<float>().swap(mesh.positions);
  g.corners = std::move(mesh.face_indices);
  for (uint32_t& v : g.corners) v = global[v];  // the decoder made every corner a local vertex
  g.offsets = std::move(mesh.face_offsets);
  return g;
}

void add_facts(stream::DecodeFacts& all, const stream::DecodeFacts& part, bool first) {
  all.cost.opcodes += part.cost.opcodes, all.cost.holes += part.cost.holes, all.cost.aux += part.cost.aux;
  all.cost.header_bytes += part.cost.header_bytes;
  if (first) {
    all.geometry = part.geometry;
  } else {
    all.geometry.max_error = std::max(all.geometry.max_error, part.geometry.max_error);
    all.geometry.tables |= part.geometry.tables;
    all.geometry.plane_residuals |= part.geometry.plane_residuals;
  }
}


// Parts first_index.. (the spans' entries) decoded on up to `threads` threads, each handed to
// place.prepare(part, index, first vertex id) on the thread that decoded it and then to
// place(part, index, first vertex id) in part order, by whichever thread finds the next one
// done (under one lock); an error from either stops the decoding. The error reported is the
// first failing part's, whatever the threads.
template <class Place>
std::optional<Status> decode_batch(std::span<const stream::StreamLayout::Part> parts,
                                   std::span<const std::vector<Copy>> copies, std::span<const uint64_t> first_global,
                                   uint32_t first_index, bool want_facts, unsigned threads, Place& place) {
  const uint32_t n = uint32_t(parts.size());
  std::vector<std::optional<GlobalPart>> ready(n);
  std::vector<std::optional<Status>> errors(n);
  std::atomic<uint32_t> first_failed{n};
  std::mutex placing;
  std::condition_variable room;
  uint32_t placed = 0;
  // At most two parts per thread decoded ahead of the next one to place: memory stays a few
  // parts deep whatever the order the threads finish in.
  const uint32_t window = 2 * core::thread_count(threads);
  core::parallel_for(n, threads, [&](size_t i) {
    const uint32_t p = uint32_t(i);
    {
      std::unique_lock<std::mutex> lock(placing);
      room.wait(lock, [&] { return p < placed + window || first_failed.load() < n; });
    }
    if (p > first_failed.load()) return;
    auto part = decode_part(parts[p], copies[p], first_global[p], want_facts);
    std::optional<Status> prepared;
    if (part.ok()) prepared = place.prepare(part.value(), first_index + p, first_global[p]);  // on this thread, unlocked
    std::lock_guard<std::mutex> lock(placing);
    if (!part.ok() || prepared) {
      Status s = part.ok() ? *prepared : part.status();
      if (!part.ok()) s.message = "part " + std::to_string(first_index + p + 1) + ": " + s.message;
      errors[p] = std::move(s);
      if (p < first_failed.load()) first_failed.store(p);
      return;
    }
    ready[p] = std::move(part).value();
    for (; placed < n && ready[placed] && placed < first_failed.load(); ++placed) {
      if (auto s = place(*ready[placed], first_index + placed, first_global[placed])) {
        errors[placed] = std::move(s);
        first_failed.store(placed);
        break;
      }
      ready[placed].reset();
    }
    room.notify_all();
  });
  if (first_failed.load() < n) return *errors[first_failed.load()];
  return std::nullopt;
}

// Copies are border vertices, a few percent of all: allowing 16 per coded byte (beyond 2^20)
// bounds a forged section's lists by the stream's size (FORMAT.md 13).
// (A streamed payload's declared size may be forged: saturated, not wrapped.)
uint64_t max_copies(uint64_t coded_bytes) { return (uint64_t{1} << 20) + 16 * std::min<uint64_t>(coded_bytes, uint64_t{1} << 56); }

// The whole layout: the parts section read first, then place.begin(vertices, coded bytes),
// then every part.
template <class Place>
std::optional<Status> decode_in_order(const stream::StreamLayout& layout, bool want_facts, unsigned threads,
                                      Place& place) {
  const uint32_t parts = uint32_t(layout.parts.size());
  std::vector<uint32_t> counts(parts);
  size_t coded_bytes = layout.parts_section.size();
  for (uint32_t p = 0; p < parts; ++p) {
    counts[p] = layout.parts[p].vertex_count;
    coded_bytes += layout.parts[p].connectivity.size() + layout.parts[p].geometry.size();
  }
  std::vector<uint64_t> first_global;
  auto stitch = read_stitch(layout.parts_section, counts, max_copies(coded_bytes), &first_global);
  if (!stitch.ok()) return stitch.status();
  if (auto s = place.begin(first_global.back(), coded_bytes)) return s;
  return decode_batch(layout.parts, stitch.value().copies, first_global, 0, want_facts, threads, place);
}

// Appends the parts to one mesh.
struct IntoMesh {
  Mesh& out;
  stream::DecodeFacts* facts;
  std::optional<Status> begin(uint64_t vertices, size_t coded_bytes) {
    // Reserved from what the parts' bytes back (64 corners per byte, as the forward decoder
    // allows), growing past it only with what really decodes.
    const uint64_t backed = (uint64_t{1} << 16) + 64 * uint64_t{coded_bytes};
    out.positions.reserve(3 * std::min<uint64_t>(vertices, backed));
    out.face_indices.reserve(std::min<uint64_t>(4 * vertices, backed));
    out.face_offsets.reserve(std::min<uint64_t>(vertices, backed) + 1);
    out.face_offsets.push_back(0);
    return std::nullopt;
  }
  std::optional<Status> prepare(const GlobalPart&, uint32_t, uint64_t) { return std::nullopt; }
  std::optional<Status> operator()(const GlobalPart& g, uint32_t index, uint64_t) {
    if (out.face_indices.size() + g.corners.size() > 0xffffffffull)
      return make_error(Error::kCorrupt, "more than 2^32 corners in the parts");
    out.positions.insert(out.positions.end(), g.positions.begin(), g.positions.end());
    const uint32_t base = uint32_t(out.face_indices.size());
    out.face_indices.insert(out.face_indices.end(), g.corners.begin(), g.corners.end());
    for (size_t f = 1; f < g.offsets.size(); ++f) out.face_offsets.push_back(base + g.offsets[f]);
    if (facts) add_facts(*facts, g.facts, index == 0);
    return std::nullopt;
  }
};

// Hands the parts to a PartSink, checking each against the counts its header declared (the
// totals the sink was told first, when it was told them).
struct IntoSink {
  PartSink& sink;
  uint32_t count = 0;
  std::vector<uint64_t> first_face{0}, first_corner{0};  // per part declared, from the connectivity headers
  const stream::StreamLayout* layout = nullptr;         // decode_in_order: every part declared at begin()
  std::optional<Status> declare(std::span<const uint8_t> connectivity) {
    auto h = conn::read_forward_header(connectivity);
    if (!h.ok()) return h.status();
    first_face.push_back(first_face.back() + uint64_t{h.value().quad_count} + h.value().polygon_count);
    first_corner.push_back(first_corner.back() + 4 * uint64_t{h.value().quad_count} + h.value().polygon_corners);
    return std::nullopt;
  }
  std::optional<Status> begin(uint64_t vertices, size_t) {
    for (const auto& part : layout->parts)
      if (auto s = declare(part.connectivity)) return s;
    StreamTotals t;
    t.parts = count, t.vertices = vertices, t.faces = first_face.back(), t.corners = first_corner.back();
    if (!sink.begin(t)) return make_error(Error::kInvalidArgument, "stopped by the caller");
    return std::nullopt;
  }
  // The part as the sink sees it; checked against its declared counts first (prepare() runs
  // before the part's turn, so a sink may write at the offsets those counts give).
  Result<DecodedPart> described(const GlobalPart& g, uint32_t index, uint64_t first_vertex) const {
    const size_t faces = g.offsets.empty() ? 0 : g.offsets.size() - 1;
    if (faces != first_face[index + 1] - first_face[index] || g.corners.size() != first_corner[index + 1] - first_corner[index])
      return make_error(Error::kCorrupt, "part " + std::to_string(index + 1) + " decodes to other counts than it declares");
    DecodedPart d;
    d.index = index, d.count = count;
    d.first_vertex = first_vertex, d.first_face = first_face[index], d.first_corner = first_corner[index];
    d.positions = g.positions, d.face_offsets = g.offsets, d.corners = g.corners;
    return d;
  }
  std::optional<Status> prepare(const GlobalPart& g, uint32_t index, uint64_t first_vertex) {
    auto d = described(g, index, first_vertex);
    if (!d.ok()) return d.status();
    if (!sink.prepare(d.value())) return make_error(Error::kInvalidArgument, "stopped by the caller");
    return std::nullopt;
  }
  std::optional<Status> operator()(const GlobalPart& g, uint32_t index, uint64_t first_vertex) {
    auto d = described(g, index, first_vertex);
    if (!d.ok()) return d.status();
    if (!sink.part(d.value())) return make_error(Error::kInvalidArgument, "stopped by the caller");
    return std::nullopt;
  }
};

}  // namespace

Result<Mesh> decode_parts(const stream::StreamLayout& layout, stream::DecodeFacts* facts, unsigned threads) {
  Mesh out;
  IntoMesh into{out, facts};
  if (auto s = decode_in_order(layout, facts != nullptr, threads, into)) return *s;
  if (out.face_offsets.size() == 1) out.face_offsets.clear();
  return out;
}

std::optional<Status> decode_parts(const stream::StreamLayout& layout, PartSink& sink, unsigned threads) {
  IntoSink into{sink, uint32_t(layout.parts.size())};
  into.layout = &layout;
  return decode_in_order(layout, false, threads, into);
}

struct PartStream::State {
  StitchReader stitch;
  IntoSink into;
  uint64_t coded_bytes;
  // Added since the last decode_pending(): their sections, copies and first global ids.
  std::vector<stream::StreamLayout::Part> pending;
  std::vector<std::vector<Copy>> copies;
  std::vector<uint64_t> first_global;
  uint32_t decoded = 0;
};

PartStream::PartStream(std::unique_ptr<State> s) : state_(std::move(s)) {}
PartStream::PartStream(PartStream&&) noexcept = default;
PartStream& PartStream::operator=(PartStream&&) noexcept = default;
PartStream::~PartStream() = default;

Result<PartStream> PartStream::open(std::span<const uint8_t> parts_section, PartSink& sink, uint64_t stream_bytes) {
  QZ_TRY_ASSIGN(stitch, StitchReader::open(parts_section, max_copies(stream_bytes)));
  const uint32_t count = stitch.part_count();
  auto s = std::unique_ptr<State>(new State{std::move(stitch), IntoSink{sink, count}, parts_section.size(), {}, {}, {}, 0});
  StreamTotals t;
  t.parts = count, t.complete = false;
  if (!sink.begin(t)) return make_error(Error::kInvalidArgument, "stopped by the caller");
  return PartStream(std::move(s));
}

uint32_t PartStream::part_count() const { return state_->stitch.part_count(); }
uint32_t PartStream::parts_added() const { return state_->stitch.parts_read(); }

std::optional<Status> PartStream::add(std::span<const uint8_t> connectivity, std::span<const uint8_t> geometry) {
  State& s = *state_;
  const uint32_t p = s.stitch.parts_read();
  if (p == s.stitch.part_count()) return make_error(Error::kCorrupt, "the part count does not match the sections");
  QZ_TRY_ASSIGN(nv, stream::leading_vertex_count(connectivity));
  if (auto e = s.into.declare(connectivity)) return e;
  const uint64_t first = s.stitch.given();
  QZ_TRY_ASSIGN(copies, s.stitch.next(nv));
  s.pending.push_back({connectivity, geometry, nv});
  s.copies.push_back(std::move(copies));
  s.first_global.push_back(first);
  s.coded_bytes += connectivity.size() + geometry.size();
  return std::nullopt;
}

std::optional<Status> PartStream::decode_pending(unsigned threads) {
  State& s = *state_;
  const uint32_t first_index = s.decoded;
  s.decoded += uint32_t(s.pending.size());
  auto e = decode_batch(s.pending, s.copies, s.first_global, first_index, false, threads, s.into);
  s.pending.clear(), s.copies.clear(), s.first_global.clear();
  return e;
}

std::optional<Status> PartStream::finish() {
  State& s = *state_;
  if (s.stitch.parts_read() != s.stitch.part_count()) return make_error(Error::kCorrupt, "the part count does not match the sections");
  if (auto e = s.stitch.finish()) return e;
  if (s.stitch.copies() > max_copies(s.coded_bytes)) return make_error(Error::kCorrupt, "bad vertex copies: more than the stream can hold");
  return std::nullopt;
}

}  // namespace quadzip::chunks
