// Geometry benchmark: quadzip format 13 (the default) at 14 and 11 bits and lossless, next to Draco 1.5.5 at
// the same -qp (-cl 10, triangulated and -preserve_polygons) and xz -9 of the OBJ text; with
// encode and decode times in-process for both codecs (best of several runs).
// Usage: bench_geometry MESH.obj... > table.tsv
#include <cstdio>
#include <filesystem>
#include <string>

#include "draco_peer.h"
#include "quadzip/io.h"
#include "quadzip/quadzip.h"

int main(int argc, char** argv) {
  using quadzip::bench::best_ms;
  std::printf("mesh\tV\tbits\tqz_geom_B\tqz_total_B\tqz_geom_bpv\tdraco_tri_geom_B\tdraco_tri_total_B\t"
              "draco_pp_geom_B\tdraco_pp_total_B\tgeom/draco_tri\ttotal/draco_tri\ttotal/draco_pp\t"
              "qz_encode_ms\tqz_decode_ms\tdraco_encode_ms\tdraco_decode_ms\tdecode_speedup\n");
  for (int a = 1; a < argc; ++a) {
    const std::string path = argv[a];
    auto obj = quadzip::io::read_mesh(path);
    if (!obj.ok()) continue;
    const quadzip::Mesh m = quadzip::bench::shape_only(obj.value().mesh);  // positions and faces only
    const std::string name = std::filesystem::path(path).stem().string();
    const double nv = double(m.vertex_count());
    for (int bits : {14, 11, 0}) {
      quadzip::EncodeOptions opt;
      opt.quantization_bits = uint32_t(bits);
      quadzip::EncodeReport rep;
      auto enc = quadzip::encode(m, opt, &rep);
      if (!enc.ok()) break;
      const double enc_ms = best_ms([&] { (void)quadzip::encode(m, opt); }, 5);
      const double dec_ms = best_ms([&] { (void)quadzip::decode(enc.value()); });
      if (bits == 0) {
        const size_t xz = quadzip::bench::compressed_size("xz", path);
        std::printf("%s\t%zu\tlossless\t%zu\t%zu\t%.2f\t%s\t%zu\t\t\t\t%.3f\t\t%.3f\t%.3f\t\t\t\n",
                    name.c_str(), m.vertex_count(), rep.bytes_geometry, rep.bytes_total,
                    8.0 * double(rep.bytes_geometry) / nv,
                    rep.geometry_mode == 3 ? ("decimal" + std::to_string(rep.decimals)).c_str()
                                           : rep.geometry_mode == 2 ? "float" : "raw",
                    xz, double(rep.bytes_total) / double(xz), enc_ms, dec_ms);
        continue;
      }
      const auto tri = quadzip::bench::run_draco(m, false, bits);
      const auto pp = quadzip::bench::run_draco(m, true, bits);
      std::printf("%s\t%zu\t%d\t%zu\t%zu\t%.2f\t%zu\t%zu\t%zu\t%zu\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.2f\n",
                  name.c_str(), m.vertex_count(), bits, rep.bytes_geometry, rep.bytes_total,
                  8.0 * double(rep.bytes_geometry) / nv, tri.geometry, tri.total, pp.geometry,
                  pp.total, double(rep.bytes_geometry) / double(tri.geometry),
                  double(rep.bytes_total) / double(tri.total), double(rep.bytes_total) / double(pp.total),
                  enc_ms, dec_ms, tri.encode_ms, tri.decode_ms, tri.decode_ms / dec_ms);
    }
    std::fflush(stdout);
  }
}
