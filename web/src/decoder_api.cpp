// The WebAssembly decoder's C interface, over the public C++ API only. JavaScript
// (web/quadzip.mjs) copies the input into the module's memory, calls qz_decode, reads the
// arrays through the getters into its own typed arrays, and frees the result.
//
// Nothing here throws into JavaScript: every failure of the library is a message in the result.
#include <cstdint>
#include <cstdlib>
#include <new>
#include <span>
#include <string>

#include "quadzip/io/json.h"
#include "quadzip/quadzip.h"

using namespace quadzip;

namespace {

struct Decoded {
  Mesh mesh;
  std::string error;      // empty on success
  std::string info_json;  // `quadzip info --json`'s object (without "file")
};

}  // namespace

extern "C" {

// Decodes n bytes at data. Returns a result to query and free with qz_free (null only when
// even that cannot be allocated). The stream's facts are left to qz_inspect: collecting them
// during the decode (the model's cost estimates) would slow every decode by a tenth.
Decoded* qz_decode(const uint8_t* data, size_t n) {
  auto* d = new (std::nothrow) Decoded;
  if (!d) return nullptr;
  auto mesh = decode(std::span<const uint8_t>(data, n));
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

}  // extern "C"
