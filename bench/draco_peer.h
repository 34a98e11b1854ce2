// Draco 1.5.5 as a peer in benchmarks (never a dependency of the library): encode in-process
// at -cl 10, measuring exactly the bytes its Edgebreaker connectivity writes and what follows.
#pragma once

#include <draco/compression/decode.h>
#include <draco/compression/mesh/mesh_edgebreaker_encoder.h>
#include <draco/io/mesh_io.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "quadzip/io.h"

namespace quadzip::bench {

using Clock = std::chrono::steady_clock;

template <class F>
inline double best_ms(F&& f, int runs = 7) {
  double best = 1e300;
  for (int i = 0; i < runs; ++i) {
    auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return best;
}

class MeteredEdgebreaker : public draco::MeshEdgebreakerEncoder {
 public:
  size_t connectivity_bytes = 0, after_connectivity = 0;

 protected:
  draco::Status EncodeConnectivity() override {
    const size_t before = buffer()->size();
    draco::Status s = draco::MeshEdgebreakerEncoder::EncodeConnectivity();
    after_connectivity = buffer()->size();
    connectivity_bytes = after_connectivity - before;
    return s;
  }
};

struct DracoResult {
  size_t connectivity = 0, geometry = 0, total = 0;  // geometry: everything after connectivity
  double encode_ms = 0, decode_ms = 0;
  bool ok = false;
};

// Draco 1.5.5 at -cl 10 with -qp `qp`, loading the OBJ as draco_encoder does (triangulated,
// or with -preserve_polygons).
inline DracoResult run_draco(const std::string& path, bool preserve_polygons, int qp) {
  DracoResult r;
  draco::Options load;
  load.SetBool("preserve_polygons", preserve_polygons);
  auto mesh = draco::ReadMeshFromFile(path, load);
  if (!mesh.ok()) return r;
  const draco::Mesh& m = *mesh.value();
  draco::EncoderOptions opt = draco::EncoderOptions::CreateDefaultOptions();
  opt.SetSpeed(0, 0);  // -cl 10
  const int pos = m.GetNamedAttributeId(draco::GeometryAttribute::POSITION);
  opt.SetAttributeInt(pos, "quantization_bits", qp);
  draco::EncoderBuffer buf;
  r.encode_ms = best_ms([&] {
    MeteredEdgebreaker enc;
    enc.SetMesh(m);
    buf.Clear();
    if (enc.Encode(opt, &buf).ok()) {
      r.connectivity = enc.connectivity_bytes;
      r.geometry = buf.size() - enc.after_connectivity;
    }
  }, 3);
  r.total = buf.size();
  r.decode_ms = best_ms([&] {
    draco::DecoderBuffer in;
    in.Init(buf.data(), buf.size());
    draco::Decoder dec;
    auto out = dec.DecodeMeshFromBuffer(&in);
    r.ok = out.ok();
  });
  return r;
}

// The mesh's shape alone (positions and faces): what the connectivity and geometry benchmarks
// compare, without texture coordinates, normals, names or colours, which both codecs would
// code as further attributes.
inline quadzip::Mesh shape_only(const quadzip::Mesh& m) {
  quadzip::Mesh s;
  s.positions = m.positions, s.face_indices = m.face_indices, s.face_offsets = m.face_offsets;
  return s;
}

// Draco on exactly what quadzip codes: positions and faces, written to a temporary OBJ.
inline DracoResult run_draco(const quadzip::Mesh& full, bool preserve_polygons, int qp) {
  const quadzip::Mesh m = shape_only(full);
  const std::string tmp = (std::filesystem::temp_directory_path() / "qz_bench_positions.obj").string();
  const std::string text = quadzip::io::write_obj(m);
  if (FILE* f = std::fopen(tmp.c_str(), "wb")) {
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  return run_draco(tmp, preserve_polygons, qp);
}

// Bytes that `TOOL -9 -c PATH` writes (bzip2, xz): the general-purpose baselines.
inline size_t compressed_size(const std::string& tool, const std::string& path) {
  size_t n = 0;
  if (FILE* p = popen((tool + " -9 -c '" + path + "' | wc -c").c_str(), "r")) {
    if (std::fscanf(p, "%zu", &n) != 1) n = 0;
    pclose(p);
  }
  return n;
}

}  // namespace quadzip::bench
