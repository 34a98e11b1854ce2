// Speed and memory at scale (issue 8): in-process encode and decode of large quad meshes by
// quadzip (default format, 14-bit positions), Draco 1.5.5 (-cl 7 and -cl 10, 14 bits, on the
// fan-triangulated mesh built in memory) and meshoptimizer 0.18 (vertex cache and fetch
// optimisation, 16-bit quantized positions at 14 bits, index + vertex codecs, and the same
// followed by zstd -19), side by side in one run. Peak memory is the heap's high-water mark
// above its level at the start of the operation, from a counting operator new (what Draco,
// meshoptimizer and quadzip allocate; zstd's malloc is not counted). Like the CLI, the process
// asks glibc for transparent huge pages (QUADZIP_NO_HUGE_PAGES=1: not), for every codec alike.
//
// Usage: bench_scale [--runs N] [--peers-up-to F] SPEC...
//   SPEC: irrtorus:M:N (6MN quads, made in process, shuffled), FILE.obj, quadify1:FILE.obj or
//   quadify2:FILE.obj (the file quadified once or twice). Peers run only on meshes of at most F
//   quads (default 5,000,000). Output: one TSV line per mesh and codec.
//   --decode-loop K: encode each mesh once, then only decode it K times (for a profiler).
//   --encode-loop K: only encode each mesh K times (for a profiler).
//   --format N: write format N (default: the newest), to compare majors in one build.
//   --quadzip-bits B: quadzip's position bits (default 14; 0: lossless, the CLI's default); the
//   peers stay at 14 bits.
//   --peak-blocks: for quadzip only, print (stderr) the blocks of at least 64 KiB alive at the
//   encode's and the decode's heap peak, largest first: what the peak is made of.
//   --threads-rows: quadzip also whole (no parts) and in parts on 2 threads (bench/run_threads.sh).
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <meshoptimizer.h>
#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "quadzip/analysis.h"
#include "../tools/quadzip/memory_setup.h"
#include "quadzip/io.h"
#include "scale_meshes.h"

// ---- a counting heap: current and peak bytes of everything allocated through operator new ----
namespace {
std::atomic<size_t> g_current{0}, g_peak{0};
constexpr size_t kHeader = 16;  // keeps max_align_t alignment

// --peak-blocks (single-threaded use only): the large live blocks, and a copy of them taken
// whenever the heap reaches a new peak.
constexpr size_t kLargeBlock = 64 * 1024, kMaxBlocks = 256;
bool g_track = false, g_track_requested = false;
struct Blocks {
  void* ptr[kMaxBlocks];
  size_t size[kMaxBlocks];
  size_t count = 0;
} g_live, g_at_peak;
void track_add(void* p, size_t n) {
  if (g_live.count < kMaxBlocks) g_live.ptr[g_live.count] = p, g_live.size[g_live.count++] = n;
}
void track_remove(void* p) {
  for (size_t i = 0; i < g_live.count; ++i)
    if (g_live.ptr[i] == p) {
      --g_live.count, g_live.ptr[i] = g_live.ptr[g_live.count], g_live.size[i] = g_live.size[g_live.count];
      return;
    }
}

void* counted_alloc(size_t n) {
  void* p = std::malloc(n + kHeader);
  if (!p) throw std::bad_alloc();
  *static_cast<size_t*>(p) = n;
  const size_t now = g_current += n;
  size_t peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {}
  if (g_track && n >= kLargeBlock) {
    track_add(p, n);
    if (now >= g_peak.load()) g_at_peak = g_live;
  }
  return static_cast<char*>(p) + kHeader;
}
void counted_free(void* q) {
  if (!q) return;
  void* p = static_cast<char*>(q) - kHeader;
  const size_t n = *static_cast<size_t*>(p);
  g_current -= n;
  if (g_track && n >= kLargeBlock) track_remove(p);
  std::free(p);
}
}  // namespace
void* operator new(size_t n) { return counted_alloc(n); }
void* operator new[](size_t n) { return counted_alloc(n); }
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, size_t) noexcept { counted_free(p); }
void operator delete[](void* p, size_t) noexcept { counted_free(p); }

namespace {

using Clock = std::chrono::steady_clock;
using quadzip::Mesh;

struct Timing {
  double min_ms = 0, median_ms = 0;
  size_t peak_bytes = 0;  // the largest high-water mark over the runs
};

// Runs f `runs` times: min and median wall time, heap high-water mark above the start.
// `what` names the operation for --peak-blocks (null: not tracked).
template <class F>
Timing measure(int runs, F&& f, const char* what = nullptr) {
  std::vector<double> t;
  size_t peak = 0;
  for (int i = 0; i < runs; ++i) {
    const size_t base = g_current.load();
    g_peak = base;
    g_live.count = g_at_peak.count = 0;
    g_track = what && g_track_requested;
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    g_track = false;
    peak = std::max(peak, g_peak.load() - base);
    if (what && g_track_requested && i == 0) {
      std::vector<size_t> sizes(g_at_peak.size, g_at_peak.size + g_at_peak.count);
      std::sort(sizes.rbegin(), sizes.rend());
      size_t listed = 0;
      for (size_t s : sizes) listed += s;
      std::fprintf(stderr, "%s: peak %.2f MB above the start, blocks >= 64 KiB alive then (%.2f MB):", what,
                   double(g_peak.load() - base) / 1e6, double(listed) / 1e6);
      for (size_t s : sizes) std::fprintf(stderr, " %.2f", double(s) / 1e6);
      std::fprintf(stderr, "\n");
    }
  }
  std::sort(t.begin(), t.end());
  return {t.front(), t[t.size() / 2], peak};
}

struct Row {
  std::string codec;
  size_t bytes = 0;
  Timing enc, dec;
};

uint32_t g_format = quadzip::kFormatMajor;  // --format N: an older major, for comparisons
uint32_t g_bits = 14;                       // --quadzip-bits B

// part_faces, threads: EncodeOptions / DecodeOptions (the default: parts, one thread); `suffix`
// names the variant in the codec column.
Row run_quadzip(const Mesh& m, int runs, uint32_t part_faces = quadzip::kDefaultPartFaces, uint32_t threads = 1,
                const std::string& suffix = "") {
  Row r{(g_bits ? "quadzip -q" + std::to_string(g_bits) : "quadzip lossless") + suffix, 0, {}, {}};
  quadzip::EncodeOptions opt;
  opt.quantization_bits = g_bits;
  opt.format = g_format;
  opt.part_faces = part_faces;
  opt.threads = threads;
  quadzip::DecodeOptions decoding;
  decoding.threads = threads;
  std::vector<uint8_t> out;
  r.enc = measure(runs, [&] {
    auto e = quadzip::encode(m, opt);
    if (!e.ok()) std::fprintf(stderr, "quadzip: %s\n", e.status().message.c_str()), std::exit(1);
    out = std::move(e).value();
  }, "quadzip encode");
  r.bytes = out.size();
  r.dec = measure(runs, [&] {
    auto d = quadzip::decode(out, decoding);
    if (!d.ok() || d.value().face_count() != m.face_count()) std::fprintf(stderr, "quadzip decode failed\n"), std::exit(1);
  }, "quadzip decode");
  return r;
}

// Part by part on 2 threads into a sink that only counts: decode_parts() of the whole stream,
// and a StreamDecoder fed it in 64 KiB pieces (as from a socket); the encode is not timed.
struct CountingSink : quadzip::PartSink {
  uint64_t faces = 0;
  bool begin(const quadzip::StreamTotals&) override { return true; }
  bool part(const quadzip::DecodedPart& p) override {
    faces += p.face_offsets.empty() ? 0 : p.face_offsets.size() - 1;
    return true;
  }
};
std::vector<Row> run_quadzip_part_by_part(const Mesh& m, int runs) {
  quadzip::EncodeOptions opt;
  opt.quantization_bits = g_bits;
  opt.format = g_format;
  const std::vector<uint8_t> out = quadzip::encode(m, opt).value();
  quadzip::DecodeOptions decoding;
  decoding.threads = 2;
  const std::string q = g_bits ? "quadzip -q" + std::to_string(g_bits) : "quadzip lossless";
  Row parts{q + " decode_parts t2", out.size(), {}, {}}, streamed{q + " streamed 64K t2", out.size(), {}, {}};
  const auto check = [&](const CountingSink& sink, bool failed) {
    if (failed || sink.faces != m.face_count()) std::fprintf(stderr, "quadzip part-by-part decode failed\n"), std::exit(1);
  };
  parts.dec = measure(runs, [&] {
    CountingSink sink;
    check(sink, quadzip::decode_parts(out, sink, decoding).has_value());
  }, "quadzip decode_parts");
  streamed.dec = measure(runs, [&] {
    CountingSink sink;
    quadzip::StreamDecoder d(sink, decoding);
    bool failed = false;
    for (size_t at = 0; at < out.size() && !failed; at += 65536)
      failed = d.feed(std::span(out).subspan(at, std::min<size_t>(65536, out.size() - at))).has_value();
    failed = failed || d.finish().has_value();
    check(sink, failed);
  }, "quadzip streamed");
  return {parts, streamed};
}

// The serial time of a decode in parts, measured: decode_parts() on one thread into a sink that
// notes when it is told the totals (the stream parsed, its checksum checked, the part table and
// the parts' headers read: all before any part decodes) and when the last part is handed over;
// the rest of the call is after every part. On one thread the parts decode in turn, so the
// time between two hand-overs is a part's decode: the longest is the largest part's work.
// Row "serial t1": encode columns the serial ms (min) and the longest part's ms (min), decode
// columns the whole call (bench/run_threads.sh reads them so).
struct TimingSink : quadzip::PartSink {
  Clock::time_point begun, last;
  double longest_ms = 0;
  bool begin(const quadzip::StreamTotals&) override {
    begun = last = Clock::now();
    return true;
  }
  bool part(const quadzip::DecodedPart&) override {
    const auto now = Clock::now();
    longest_ms = std::max(longest_ms, std::chrono::duration<double, std::milli>(now - last).count());
    last = now;
    return true;
  }
};
Row run_quadzip_serial(const Mesh& m, int runs) {
  quadzip::EncodeOptions opt;
  opt.quantization_bits = g_bits;
  opt.format = g_format;
  const std::vector<uint8_t> out = quadzip::encode(m, opt).value();
  const std::string q = g_bits ? "quadzip -q" + std::to_string(g_bits) : "quadzip lossless";
  Row r{q + " serial t1", out.size(), {}, {}};
  std::vector<double> serial;
  double longest = 1e300;
  r.dec = measure(runs, [&] {
    TimingSink sink;
    const auto t0 = Clock::now();
    if (quadzip::decode_parts(out, sink, quadzip::DecodeOptions{})) std::fprintf(stderr, "quadzip decode_parts failed\n"), std::exit(1);
    const auto t1 = Clock::now();
    serial.push_back(std::chrono::duration<double, std::milli>((sink.begun - t0) + (t1 - sink.last)).count());
    longest = std::min(longest, sink.longest_ms);
  });
  r.enc.min_ms = *std::min_element(serial.begin(), serial.end()), r.enc.median_ms = longest;
  return r;
}

// The mesh as Draco holds a loaded OBJ: one point per vertex, each quad as two triangles.
std::unique_ptr<draco::Mesh> to_draco(const Mesh& m) {
  auto d = std::make_unique<draco::Mesh>();
  const uint32_t nv = uint32_t(m.vertex_count());
  d->set_num_points(nv);
  draco::GeometryAttribute ga;
  ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  const int att = d->AddAttribute(ga, true, nv);
  for (uint32_t v = 0; v < nv; ++v)
    d->attribute(att)->SetAttributeValue(draco::AttributeValueIndex(v), &m.positions[3 * size_t{v}]);
  for (size_t f = 0; f < m.face_count(); ++f) {
    const auto c = m.face(f);
    for (size_t k = 1; k + 1 < c.size(); ++k)
      d->AddFace({draco::PointIndex(c[0]), draco::PointIndex(c[k]), draco::PointIndex(c[k + 1])});
  }
  return d;
}

Row run_draco(const draco::Mesh& dm, int level, int runs) {
  Row r{"draco -cl " + std::to_string(level), 0, {}, {}};
  draco::EncoderBuffer buf;
  r.enc = measure(runs, [&] {
    draco::Encoder enc;
    enc.SetSpeedOptions(10 - level, 10 - level);
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
    buf.Clear();
    if (!enc.EncodeMeshToBuffer(dm, &buf).ok()) std::fprintf(stderr, "draco encode failed\n"), std::exit(1);
  });
  r.bytes = buf.size();
  r.dec = measure(runs, [&] {
    draco::DecoderBuffer in;
    in.Init(buf.data(), buf.size());
    draco::Decoder dec;
    auto out = dec.DecodeMeshFromBuffer(&in);
    if (!out.ok()) std::fprintf(stderr, "draco decode failed\n"), std::exit(1);
  });
  return r;
}

// meshoptimizer's recommended pipeline for compression: reorder for the vertex cache and
// fetch, quantize positions to 14 bits in 16-bit lanes (8-byte vertices), then the index and
// vertex codecs; "+zstd" compresses both with zstd -19 as well.
std::vector<Row> run_meshopt(const Mesh& m, int runs) {
  const size_t nv = m.vertex_count();
  std::vector<uint32_t> tri;
  tri.reserve(6 * m.face_count());
  for (size_t f = 0; f < m.face_count(); ++f) {
    const auto c = m.face(f);
    for (size_t k = 1; k + 1 < c.size(); ++k) tri.insert(tri.end(), {c[0], c[k], c[k + 1]});
  }
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (size_t i = 0; i < 3 * nv; ++i) lo[i % 3] = std::min(lo[i % 3], m.positions[i]), hi[i % 3] = std::max(hi[i % 3], m.positions[i]);
  const float extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-30f});
  std::vector<uint8_t> vbuf, ibuf, zv, zi;
  size_t out_vertices = 0;
  Row plain{"meshopt", 0, {}, {}}, packed{"meshopt+zstd", 0, {}, {}};
  plain.enc = measure(runs, [&] {
    std::vector<uint32_t> idx(tri.size());
    meshopt_optimizeVertexCache(idx.data(), tri.data(), tri.size(), nv);
    std::vector<uint32_t> remap(nv);
    out_vertices = meshopt_optimizeVertexFetchRemap(remap.data(), idx.data(), idx.size(), nv);
    meshopt_remapIndexBuffer(idx.data(), idx.data(), idx.size(), remap.data());
    std::vector<uint16_t> q(4 * out_vertices, 0);
    for (size_t v = 0; v < nv; ++v)
      if (remap[v] != ~0u)
        for (int k = 0; k < 3; ++k)
          q[4 * size_t{remap[v]} + k] = uint16_t((m.positions[3 * v + k] - lo[k]) / extent * 16383.0f + 0.5f);
    vbuf.resize(meshopt_encodeVertexBufferBound(out_vertices, 8));
    vbuf.resize(meshopt_encodeVertexBuffer(vbuf.data(), vbuf.size(), q.data(), out_vertices, 8));
    ibuf.resize(meshopt_encodeIndexBufferBound(idx.size(), out_vertices));
    ibuf.resize(meshopt_encodeIndexBuffer(ibuf.data(), ibuf.size(), idx.data(), idx.size()));
  });
  plain.bytes = vbuf.size() + ibuf.size();
  auto zstd = [](const std::vector<uint8_t>& in, std::vector<uint8_t>& out) {
    out.resize(ZSTD_compressBound(in.size()));
    out.resize(ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 19));
  };
  packed.enc = plain.enc;
  const auto zt = measure(1, [&] { zstd(vbuf, zv), zstd(ibuf, zi); });
  packed.enc.min_ms += zt.min_ms, packed.enc.median_ms += zt.min_ms;
  packed.bytes = zv.size() + zi.size();
  auto decode = [&](const uint8_t* v, size_t vn, const uint8_t* i, size_t in) {
    std::vector<uint16_t> q(4 * out_vertices);
    std::vector<uint32_t> idx(tri.size());
    if (meshopt_decodeVertexBuffer(q.data(), out_vertices, 8, v, vn) != 0 ||
        meshopt_decodeIndexBuffer(idx.data(), idx.size(), i, in) != 0)
      std::fprintf(stderr, "meshopt decode failed\n"), std::exit(1);
  };
  plain.dec = measure(runs, [&] { decode(vbuf.data(), vbuf.size(), ibuf.data(), ibuf.size()); });
  packed.dec = measure(runs, [&] {
    std::vector<uint8_t> v(vbuf.size()), i(ibuf.size());
    ZSTD_decompress(v.data(), v.size(), zv.data(), zv.size());
    ZSTD_decompress(i.data(), i.size(), zi.data(), zi.size());
    decode(v.data(), v.size(), i.data(), i.size());
  });
  return {plain, packed};
}

Mesh load(const std::string& spec, std::string& name) {
  if (spec.rfind("irrtorus:", 0) == 0) {
    unsigned M = 0, N = 0;
    std::sscanf(spec.c_str() + 9, "%u:%u", &M, &N);
    name = "irrtorus_" + std::to_string(M) + "x" + std::to_string(N);
    return quadzip::bench::irregular_torus(M, N);
  }
  int times = 0;
  std::string path = spec;
  if (spec.rfind("quadify1:", 0) == 0) times = 1, path = spec.substr(9);
  if (spec.rfind("quadify2:", 0) == 0) times = 2, path = spec.substr(9);
  auto obj = quadzip::io::read_obj(path);
  if (!obj.ok()) std::fprintf(stderr, "%s\n", obj.status().message.c_str()), std::exit(1);
  Mesh m;
  m.positions = obj.value().mesh.positions, m.face_indices = obj.value().mesh.face_indices;
  m.face_offsets = obj.value().mesh.face_offsets;
  for (int i = 0; i < times; ++i) m = quadzip::quadify(m).value();
  name = std::filesystem::path(path).stem().string() + (times ? "_quadified" + std::to_string(times) : "");
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  quadzip::cli::use_huge_pages(argv);  // the CLI's huge pages; every codec here shares the allocator
  int runs = 3, decode_loop = 0, encode_loop = 0;
  bool threads_rows = false;  // --threads-rows: also quadzip whole, and in parts on 2 threads
  size_t peers_up_to = 5000000;
  std::vector<std::string> specs;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--runs" && a + 1 < argc) runs = std::atoi(argv[++a]);
    else if (s == "--peers-up-to" && a + 1 < argc) peers_up_to = std::strtoull(argv[++a], nullptr, 10);
    else if (s == "--decode-loop" && a + 1 < argc) decode_loop = std::atoi(argv[++a]);
    else if (s == "--encode-loop" && a + 1 < argc) encode_loop = std::atoi(argv[++a]);
    else if (s == "--format" && a + 1 < argc) g_format = uint32_t(std::atoi(argv[++a]));
    else if (s == "--peak-blocks") g_track_requested = true;
    else if (s == "--threads-rows") threads_rows = true;
    else if (s == "--quadzip-bits" && a + 1 < argc) g_bits = uint32_t(std::atoi(argv[++a]));
    else specs.push_back(s);
  }
  std::printf("mesh\tV\tF\tcodec\tbytes\tencode_ms_min\tencode_ms_median\tdecode_ms_min\tdecode_ms_median\t"
              "decode_Mfaces_s\tencode_peak_MB\tdecode_peak_MB\tmesh_arrays_MB\n");
  for (const std::string& spec : specs) {
    std::string name;
    const Mesh m = load(spec, name);
    if (decode_loop || encode_loop) {
      quadzip::EncodeOptions opt;
      opt.quantization_bits = g_bits;
      opt.format = g_format;
      for (int i = 1; i < encode_loop; ++i) (void)quadzip::encode(m, opt);
      const std::vector<uint8_t> qz = quadzip::encode(m, opt).value();
      for (int i = 0; i < decode_loop; ++i) (void)quadzip::decode(qz);
      continue;
    }
    const double arrays = double(m.positions.size() * 4 + m.face_indices.size() * 4);
    std::vector<Row> rows = {run_quadzip(m, runs)};
    if (threads_rows) {
      // Parts on threads (issue 22): the whole mesh as one, then in parts on 1 and 2 threads.
      rows.push_back(run_quadzip(m, runs, 0, 1, " whole"));
      rows.push_back(run_quadzip(m, runs, quadzip::kDefaultPartFaces, 2, " parts t2"));
      for (Row& r : run_quadzip_part_by_part(m, runs)) rows.push_back(r);
      rows.push_back(run_quadzip_serial(m, runs));
    }
    if (m.face_count() <= peers_up_to) {
      const auto dm = to_draco(m);
      rows.push_back(run_draco(*dm, 7, runs));
      rows.push_back(run_draco(*dm, 10, runs));
      for (Row& r : run_meshopt(m, runs)) rows.push_back(r);
    }
    for (const Row& r : rows)
      std::printf("%s\t%zu\t%zu\t%s\t%zu\t%.1f\t%.1f\t%.1f\t%.1f\t%.2f\t%.2f\t%.2f\t%.2f\n", name.c_str(),
                  m.vertex_count(), m.face_count(), r.codec.c_str(), r.bytes, r.enc.min_ms, r.enc.median_ms,
                  r.dec.min_ms, r.dec.median_ms, double(m.face_count()) / (r.dec.min_ms * 1e3),
                  double(r.enc.peak_bytes) / 1e6, double(r.dec.peak_bytes) / 1e6, arrays / 1e6);
    std::fflush(stdout);
  }
}
