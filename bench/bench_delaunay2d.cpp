// Delaunay2D (format 4) against Draco 1.5.5 on the mesh kinds of design/delaunay2d.md, and how
// encode and decode time grow from 1k to 1M vertices. Prints Markdown (docs/BENCHMARKS_DELAUNAY2D.md).
// Usage: bench_delaunay2d [max_vertices]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "draco_peer.h"
#include "planar_meshes.h"
#include "quadzip/quadzip.h"

using namespace quadzip;
using namespace quadzip::gen2d;

namespace {

struct Made {
  Mesh mesh;
  const char* note;
};

// One mesh of `kind` with about n vertices. Integer coordinates below 2^14, so that the
// lossless file holds exactly what Draco's 14-bit quantization keeps.
Made make(const std::string& kind, size_t n, std::mt19937& rng) {
  const int64_t range = int64_t{1} << 14;
  const int k = std::max(3, int(std::lround(std::sqrt(double(n)))) - 1);
  const int64_t cell = range / (k + 1);
  Planar m;
  std::vector<float> z;
  const char* note = "";
  if (kind == "grid") {
    m = grid(rng, k, cell, 0, false, kAll), note = "exact grid, one diagonal direction";
  } else if (kind == "rgrid") {
    m = grid(rng, k, cell, 0, true, kAll), note = "exact grid, random diagonals";
  } else if (kind == "jgrid") {
    m = grid(rng, k, cell, cell / 5, true, kAll), note = "jittered grid, random diagonals";
  } else if (kind == "holes") {
    const int kk = std::max(k, 12), h = kk / 4;
    m = grid(rng, kk, range / (kk + 1), range / (kk + 1) / 5, true, [&](int x, int y) {
      return !(x >= kk - h && y >= kk - h) && !(h <= x && x < h + 2 && h <= y && y < h + 2) &&
             !(2 * h <= x && x < 2 * h + 3 && h <= y && y < h + 3);
    });
    note = "L outline, two holes, jittered";
  } else {
    m = delaunay(random_points(rng, n, range));
    const size_t edges = m.tris.size() / 2;
    if (kind == "delaunay") note = "Delaunay of random points";
    if (kind == "fewflips") random_flips(rng, m, n / 20), note = "n/20 random flips (gen2d)";
    if (kind == "edges5") random_flips(rng, m, edges / 20), note = "5% of the edges flipped";
    if (kind == "flipped") random_flips(rng, m, n / 3), note = "n/3 random flips";
    if (kind == "tin") {
      random_flips(rng, m, n * 12 / 100), note = "terrain: 12% flips, z per vertex";
      for (const Point& q : m.pts) z.push_back(float(std::sin(double(q.x) / 1400) * std::cos(double(q.y) / 1100) * 300));
    }
  }
  return {to_mesh(rng, m, false, Coords::kIntegers, 0, z.empty() ? nullptr : &z), note};
}

}  // namespace

int main(int argc, char** argv) {
  const size_t max_n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000000;
  std::mt19937 rng(2026);
  EncodeOptions lossless;
  lossless.method = Method::kDelaunay2D;
  lossless.allow_fallback = false;

  std::printf("## Delaunay2D (format 4) against Draco 1.5.5\n\n");
  std::printf("Connectivity bytes: ours = the format-4 section minus its geometry block (flags, counts, "
              "loop sizes, flip count, range-coded round bits); Draco = what its Edgebreaker "
              "`EncodeConnectivity()` writes at `-cl 10` on the same triangles (OBJ of the same mesh). "
              "Whole files: ours lossless on integer x,y below 2^14 (exactly the "
              "precision Draco keeps at `-qp 14`; the terrain's z is a float32 kept exactly by us, "
              "quantized by Draco), Draco `-qp 14 -cl 10`. One mesh per row.\n\n");
  std::printf("| kind | V | F | flips | flips/V | rounds | ours conn B | ours bpv | Draco conn B | Draco bpv | conn ours/Draco | ours file B | Draco -qp14 file B | file ours/Draco |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const char* kinds[] = {"delaunay", "fewflips", "edges5", "tin", "flipped", "jgrid", "holes", "rgrid", "grid"};
  for (size_t n : {size_t{1000}, size_t{10000}, size_t{100000}}) {
    if (n > max_n) break;
    for (const char* kind : kinds) {
      Made m = make(kind, n, rng);
      EncodeReport rep;
      auto e = encode(m.mesh, lossless, &rep);
      if (!e.ok()) {
        std::printf("| %s | %zu | failed: %s |\n", kind, m.mesh.vertex_count(), e.status().message.c_str());
        continue;
      }
      const auto d = bench::run_draco(m.mesh, false, 14);
      const double nv = double(m.mesh.vertex_count());
      std::printf("| %s | %zu | %zu | %llu | %.3f | %u | %zu | %.3f | %zu | %.3f | %.3f | %zu | %zu | %.3f |\n", kind,
                  m.mesh.vertex_count(), m.mesh.face_count(), (unsigned long long)rep.flips, double(rep.flips) / nv,
                  rep.rounds, rep.bytes_connectivity, 8.0 * double(rep.bytes_connectivity) / nv, d.connectivity,
                  8.0 * double(d.connectivity) / nv, double(rep.bytes_connectivity) / double(std::max<size_t>(1, d.connectivity)),
                  e.value().size(), d.total, double(e.value().size()) / double(std::max<size_t>(1, d.total)));
      std::fflush(stdout);
    }
  }
  std::printf("\n### Time against size (lossless, best of 3, in-process)\n\n");
  std::printf("| kind | V | encode ms | decode ms | encode us/V | decode us/V | Draco -qp14 encode ms | Draco decode ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const char* kind : {"delaunay", "fewflips", "jgrid"}) {
    for (size_t n = 1000; n <= max_n; n *= 10) {
      Made m = make(kind, n, rng);
      std::vector<uint8_t> bytes;
      const double enc = bench::best_ms([&] { bytes = encode(m.mesh, lossless).value(); }, n >= 1000000 ? 1 : 3);
      const double dec = bench::best_ms([&] { (void)decode(bytes); }, n >= 1000000 ? 1 : 3);
      const auto d = bench::run_draco(m.mesh, false, 14);
      const double nv = double(m.mesh.vertex_count());
      std::printf("| %s | %zu | %.1f | %.1f | %.2f | %.2f | %.1f | %.1f |\n", kind, m.mesh.vertex_count(), enc, dec,
                  1000 * enc / nv, 1000 * dec / nv, d.encode_ms, d.decode_ms);
      std::fflush(stdout);
    }
  }
  return 0;
}
