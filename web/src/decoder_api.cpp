// The WebAssembly decoder's C interface, over the public C++ API only. JavaScript
// (web/quadzip.mjs) copies the input into the module's memory, calls qz_decode, reads the
// arrays through the getters into its own typed arrays, and frees the result; or feeds a
// stream piece by piece (qz_stream_*) and reads each part as it is decoded.
//
// Nothing here throws into JavaScript: every failure of the library is a message in the result.
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <vector>

#include "quadzip/io/json.h"
#include "quadzip/quadzip.h"

using namespace quadzip;

namespace {

struct Decoded {
  Mesh mesh;
  std::string error;      // empty on success
  std::string info_json;  // `quadzip info --json`'s object (without "file")
};

// A decoded part kept until JavaScript has read it (qz_stream_pop).
struct Part {
  uint32_t index = 0, count = 1;
  uint64_t first_vertex = 0, first_face = 0;
  std::vector<float> positions;
  std::vector<uint32_t> face_sizes, corners;
};

struct Streamed : PartSink {
  std::deque<Part> ready;
  std::unique_ptr<StreamDecoder> decoder;
  std::string error;
  bool begin(const StreamTotals&) override { return true; }
  bool part(const DecodedPart& d) override {
    Part p;
    p.index = d.index, p.count = d.count, p.first_vertex = d.first_vertex, p.first_face = d.first_face;
    p.positions.assign(d.positions.begin(), d.positions.end());
    p.corners.assign(d.corners.begin(), d.corners.end());
    p.face_sizes.resize(d.face_offsets.empty() ? 0 : d.face_offsets.size() - 1);
    for (size_t f = 0; f < p.face_sizes.size(); ++f) p.face_sizes[f] = d.face_offsets[f + 1] - d.face_offsets[f];
    ready.push_back(std::move(p));
    return true;
  }
  // 0, or 1 with the message in `error` (kept: every later call fails alike).
  int result(const std::optional<Status>& s) {
    if (s && error.empty()) error = s->message;
    return error.empty() ? 0 : 1;
  }
};

}  // namespace

extern "C" {

// Decodes n bytes at data, a stream in parts on up to `threads` threads (the threaded build
// only; JavaScript asks for no more than its pool of workers plus the calling thread, as a
// thread beyond them would wait for a worker that the blocked caller cannot start). Returns a
// result to query and free with qz_free (null only when even that cannot be allocated). The
// stream's facts are left to qz_inspect: collecting them during the decode (the model's cost
// estimates) would slow every decode by a tenth.
Decoded* qz_decode(const uint8_t* data, size_t n, uint32_t threads) {
  auto* d = new (std::nothrow) Decoded;
  if (!d) return nullptr;
  DecodeOptions options;
  options.threads = threads ? threads : 1;  // 0 would mean every core, not the workers there are
  auto mesh = decode(std::span<const uint8_t>(data, n), nullptr, options);
  if (mesh.ok()) d->mesh = std::move(mesh).value();
  else d->error = mesh.status().message;
  return d;
}

// The facts of the stream at data (`quadzip info --json`'s object, without "file") in
// qz_info_json, or an error; no mesh.
Decoded* qz_inspect(const uint8_t* data, size_t n) {
  auto* d = new (std::nothrow) Decoded;
  if (!d) return nullptr;
  auto info = inspect(std::span<const uint8_t>(data, n));
  if (info.ok()) d->info_json = io::stream_info_json(info.value());
  else d->error = info.status().message;
  return d;
}

void qz_free(Decoded* d) { delete d; }
const char* qz_error(const Decoded* d) { return d->error.c_str(); }
const char* qz_info_json(const Decoded* d) { return d->info_json.c_str(); }

size_t qz_vertex_count(const Decoded* d) { return d->mesh.vertex_count(); }
const float* qz_positions(const Decoded* d) { return d->mesh.positions.data(); }
size_t qz_face_count(const Decoded* d) { return d->mesh.face_count(); }
const uint32_t* qz_face_offsets(const Decoded* d) { return d->mesh.face_offsets.data(); }
size_t qz_corner_count(const Decoded* d) { return d->mesh.face_indices.size(); }
const uint32_t* qz_corners(const Decoded* d) { return d->mesh.face_indices.data(); }

size_t qz_uv_count(const Decoded* d) { return d->mesh.texcoord_indices.empty() ? 0 : d->mesh.texcoords.size() / 2; }
int qz_has_uvs(const Decoded* d) { return !d->mesh.texcoord_indices.empty(); }
const float* qz_uvs(const Decoded* d) { return d->mesh.texcoords.data(); }
const uint32_t* qz_uv_indices(const Decoded* d) { return d->mesh.texcoord_indices.data(); }
size_t qz_normal_count(const Decoded* d) { return d->mesh.normal_indices.empty() ? 0 : d->mesh.normals.size() / 3; }
int qz_has_normals(const Decoded* d) { return !d->mesh.normal_indices.empty(); }
const float* qz_normals(const Decoded* d) { return d->mesh.normals.data(); }
const uint32_t* qz_normal_indices(const Decoded* d) { return d->mesh.normal_indices.data(); }
int qz_has_colors(const Decoded* d) { return !d->mesh.colors.empty(); }
const float* qz_colors(const Decoded* d) { return d->mesh.colors.data(); }

const char* qz_version() { return QUADZIP_VERSION_STRING; }

// Decoding while the bytes arrive (quadzip::StreamDecoder): feed pieces, then finish; after
// each call the parts decoded so far wait in order (qz_stream_ready), read through the
// getters of the oldest and dropped with qz_stream_pop.
Streamed* qz_stream_new() {
  auto* s = new (std::nothrow) Streamed;
  if (!s) return nullptr;
  s->decoder = std::unique_ptr<StreamDecoder>(new (std::nothrow) StreamDecoder(*s));
  if (!s->decoder) {
    delete s;
    return nullptr;
  }
  return s;
}
int qz_stream_feed(Streamed* s, const uint8_t* data, size_t n) {
  return s->result(s->decoder->feed(std::span<const uint8_t>(data, n)));
}
int qz_stream_finish(Streamed* s) { return s->result(s->decoder->finish()); }
const char* qz_stream_error(const Streamed* s) { return s->error.c_str(); }
void qz_stream_free(Streamed* s) { delete s; }
size_t qz_stream_ready(const Streamed* s) { return s->ready.size(); }
void qz_stream_pop(Streamed* s) { s->ready.pop_front(); }
uint32_t qz_part_index(const Streamed* s) { return s->ready.front().index; }
uint32_t qz_part_count(const Streamed* s) { return s->ready.front().count; }
double qz_part_first_vertex(const Streamed* s) { return double(s->ready.front().first_vertex); }
double qz_part_first_face(const Streamed* s) { return double(s->ready.front().first_face); }
size_t qz_part_vertex_count(const Streamed* s) { return s->ready.front().positions.size() / 3; }
const float* qz_part_positions(const Streamed* s) { return s->ready.front().positions.data(); }
size_t qz_part_face_count(const Streamed* s) { return s->ready.front().face_sizes.size(); }
const uint32_t* qz_part_face_sizes(const Streamed* s) { return s->ready.front().face_sizes.data(); }
size_t qz_part_corner_count(const Streamed* s) { return s->ready.front().corners.size(); }
const uint32_t* qz_part_corners(const Streamed* s) { return s->ready.front().corners.data(); }

}  // extern "C"
