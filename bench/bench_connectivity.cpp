// Connectivity benchmark: quadzip format 1 and 2 next to bzip2 of the thesis's ASCII codes and
// Draco 1.5.5 at -cl 10 (triangulated and -preserve_polygons), all in one process and one run.
// Draco's connectivity bytes are measured exactly: an Edgebreaker encoder subclass records what
// EncodeConnectivity() appends to the buffer. Decode times are in-process, best of several runs.
//
// Usage: bench_connectivity MESH.obj... > table.tsv
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "draco_peer.h"
#include "connectivity/edge_table.h"
#include "connectivity/forward_codec.h"
#include "quadzip/io.h"
#include "quadzip/analysis.h"
#include "quadzip/quadzip.h"

namespace {

using quadzip::bench::best_ms;
using quadzip::bench::run_draco;
using quadzip::bench::DracoResult;

size_t bzip2_size(const std::string& text) {
  const std::string tmp = std::filesystem::temp_directory_path() / "qz_bench_codes.txt";
  if (FILE* f = std::fopen(tmp.c_str(), "wb")) {
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  return quadzip::bench::compressed_size("bzip2", tmp);
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("mesh\tV\tF\tqz_v1_B\tqz_v2_B\tqz_v2_bpv\tqz_v2_opcodes_B\tqz_v2_aux_B\tbzip2_codes_B\t"
              "draco_tri_B\tdraco_pp_B\tv2/draco_tri\tv2/draco_pp\tv2/bzip2\t"
              "qz_v2_conn_decode_ms\tqz_v2_decode_ms\tqz_v2_Mfaces_per_s\tdraco_tri_decode_ms\t"
              "qz_v2_encode_ms\tdraco_tri_encode_ms\n");
  for (int a = 1; a < argc; ++a) {
    const std::string path = argv[a];
    auto obj = quadzip::io::read_obj(path);
    if (!obj.ok()) {
      std::fprintf(stderr, "%s\n", obj.status().message.c_str());
      continue;
    }
    const quadzip::Mesh m = quadzip::bench::shape_only(obj.value().mesh);  // positions and faces only
    quadzip::EncodeReport r1, r2;
    quadzip::EncodeOptions o1, o2;
    o1.format = 1;
    o2.part_faces = 0;  // one conquest, as Draco's one Edgebreaker stream (parts are for threads)
    auto s1 = quadzip::encode(m, o1, &r1);
    auto s2 = quadzip::encode(m, o2, &r2);
    if (!s2.ok() || r2.format < 2) {
      std::fprintf(stderr, "%s: cannot encode\n", path.c_str());
      continue;
    }
    // Polygon meshes have no format 1 stream and no thesis codes: those columns are 0.
    auto codes = quadzip::thesis_files(m);
    const size_t bz = codes.ok() ? bzip2_size(codes.value().codes) : 0;
    if (!s1.ok()) r1.bytes_connectivity = 0;
    const double enc_ms = best_ms([&] { (void)quadzip::encode(m, o2); }, 5);
    const double dec_ms = best_ms([&] { (void)quadzip::decode(s2.value()); });
    // Connectivity alone: the section without the container, positions and final validation.
    const auto& bytes = s2.value();
    const size_t conn_at = 20 + 1 + (r2.bytes_connectivity < 128 ? 1 : r2.bytes_connectivity < 16384 ? 2 : 3);
    std::span<const uint8_t> section(bytes.data() + conn_at, r2.bytes_connectivity);
    const double conn_ms = best_ms([&] { (void)quadzip::conn::decode_forward_connectivity(section, nullptr); });
    const DracoResult tri = run_draco(m, false, 11), pp = run_draco(m, true, 11);
    const std::string name = std::filesystem::path(path).stem().string();
    std::printf("%s\t%zu\t%zu\t%zu\t%zu\t%.3f\t%.1f\t%.1f\t%zu\t%zu\t%zu\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.2f\t%.3f\t%.3f\t%.3f\n",
                name.c_str(), m.vertex_count(), m.face_count(), r1.bytes_connectivity,
                r2.bytes_connectivity, 8.0 * double(r2.bytes_connectivity) / double(m.vertex_count()),
                r2.bytes_opcodes, r2.bytes_aux, bz, tri.connectivity, pp.connectivity,
                double(r2.bytes_connectivity) / double(tri.connectivity),
                double(r2.bytes_connectivity) / double(pp.connectivity),
                bz ? double(r2.bytes_connectivity) / double(bz) : 0.0, conn_ms, dec_ms,
                double(m.face_count()) / conn_ms / 1000.0, tri.decode_ms, enc_ms, tri.encode_ms);
    std::fflush(stdout);
  }
}
