// quadzip command-line tool: compress, decompress, verify, info, export-thesis.
// Errors are one line `quadzip: error: ...` on stderr and exit code 1 (2 for usage errors).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>

#include <thread>
#include <unistd.h>

#include "batch.h"
#include "memory_setup.h"
#include "part_writers.h"
#include "ply_parts.h"
#include "progress.h"
#include "quadzip/io.h"
#include "quadzip/analysis.h"
#include "quadzip/quadzip.h"

namespace fs = std::filesystem;
using namespace quadzip;

namespace {

struct Failure {
  std::string message;
};

bool g_quiet = false;

void warn(const std::string& msg) {
  if (!g_quiet) std::fprintf(stderr, "quadzip: warning: %s\n", msg.c_str());
}

// "-" names standard input or output wherever a file is read or written.
bool is_stdio(const std::string& path) { return path == "-"; }
// What messages call a file: "<stdin>" / "<stdout>" for "-".
std::string display_name(const std::string& path, bool output = false) {
  return is_stdio(path) ? (output ? "<stdout>" : "<stdin>") : path;
}

// Standard input, read once (binary-safe), for the commands that take "-"; each piece also
// goes to on_piece as it arrives.
std::vector<uint8_t> read_stdin(const std::function<void(std::span<const uint8_t>)>& on_piece = {}) {
  std::vector<uint8_t> data;
  // read(2), not fread: fread waits until its buffer is full, so pieces of a slow pipe
  // would sit there instead of being decoded.
  uint8_t buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Failure{std::string("<stdin>: read error: ") + std::strerror(errno)};
    if (n == 0) return data;
    data.insert(data.end(), buf, buf + n);
    if (on_piece) on_piece({buf, size_t(n)});
  }
}

// A file's bytes, mapped (io::FileBytes), or standard input's for "-".
io::FileBytes load_bytes(const std::string& path) {
  if (is_stdio(path)) return io::FileBytes(read_stdin());
  auto d = io::FileBytes::read(path);
  if (!d.ok()) throw Failure{d.status().message};
  return std::move(d).value();
}

// A mapped input that another program cuts short while it is read raises SIGBUS: say so
// instead of dying with "Bus error", and remove the temporary files of the outputs being
// written part by part (decompress writes a stream's parts while its mapped input is read;
// other outputs are written whole, after their input is read).
extern "C" void on_bus_error(int) {
  io::remove_partial_files();
  static constexpr char kMessage[] =
      "quadzip: error: an input file was cut short while it was being read (changed by another program?); "
      "nothing written\n";
  [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  ::_exit(1);
}

std::string_view as_text(const std::vector<uint8_t>& b) {
  return {reinterpret_cast<const char*>(b.data()), b.size()};
}

// Parses OBJ or PLY bytes or fails with their problems named; warns about what is dropped.
io::MeshFile parse_mesh_or_fail(const io::FileBytes& bytes, const std::string& name,
                                cli::Progress* progress = nullptr) {
  auto obj = progress && progress->on() ? io::parse_mesh(bytes.text(), name, [&](double f) { progress->set_fraction(f); })
                                        : io::parse_mesh(bytes.text(), name);
  if (!obj.ok()) throw Failure{obj.status().message};
  for (const std::string& w : obj.value().warnings) warn(name + ": " + w);
  return std::move(obj).value();
}

// Reads an OBJ or PLY file (or standard input for "-").
io::MeshFile load_obj(const std::string& path, cli::Progress* progress = nullptr) {
  return parse_mesh_or_fail(load_bytes(path), display_name(path), progress);
}

// An encoder error with the face's source line when it names a face.
Failure mesh_failure(const std::string& path, const io::MeshFile& obj, const Status& s) {
  std::string where = path;
  if (s.face >= 0 && size_t(s.face) < obj.face_lines.size())
    where += ":" + std::to_string(obj.face_lines[s.face]);
  return Failure{where + ": " + s.message + (s.hint.empty() ? "" : "; " + s.hint)};
}

double bpv(size_t bytes, size_t vertices) {
  return vertices ? 8.0 * double(bytes) / double(vertices) : 0.0;
}

std::string default_output(const std::string& in, const char* ext) {
  return fs::path(in).replace_extension(ext).string();
}

// A file written whole or not at all; "-" is standard output (written once, at the end, so
// a failure before it leaves nothing there either).
void write_out(const std::string& path, std::string_view bytes, bool force) {
  if (is_stdio(path)) {
    if (std::fwrite(bytes.data(), 1, bytes.size(), stdout) != bytes.size() || std::fflush(stdout) != 0)
      throw Failure{"<stdout>: write failed"};
    return;
  }
  if (auto s = io::write_file_atomic(path, bytes, force)) throw Failure{s->message};
}

// Binary data is not written to a terminal (as gzip and xz do).
void refuse_binary_to_terminal(const std::string& out) {
  if (is_stdio(out) && isatty(fileno(stdout)))
    throw Failure{"<stdout> is a terminal: .qz data is binary; use -o FILE or a pipe"};
}

// Where a command's report goes: stdout, unless stdout carries the data.
std::FILE* report_stream(const std::string& out) { return is_stdio(out) ? stderr : stdout; }

// Encodes with the user's options; warns when the format or method asked for fell back.
std::vector<uint8_t> encode_or_fail(const std::string& in, const io::MeshFile& obj,
                                    const EncodeOptions& opt, EncodeReport& rep) {
  auto enc = encode(obj.mesh, opt, &rep);
  if (!enc.ok()) throw mesh_failure(in, obj, enc.status());
  if (!rep.fallback_reason.empty() && opt.method == Method::kDelaunay2D)
    warn(in + ": wrote format " + std::to_string(rep.format) + " (the polygon coder) instead of delaunay2d: " +
         rep.fallback_reason);
  else if (!rep.fallback_reason.empty())
    warn(in + ": wrote format 1 because format " + std::to_string(kFormatMajor) + " could not code this mesh (" +
         rep.fallback_reason + "); please report it");
  if (rep.face_list)
    warn(in + ": not a clean manifold (" + rep.repair_reason + "); coded exactly as its faces as they are (format " +
         std::to_string(rep.format) + ", a face list: smaller than manifold pieces plus edits); --strict refuses such input");
  if (rep.repaired) {
    // Messy input, coded exactly anyway: say what the strict codec would have refused.
    std::string what = std::to_string(rep.repair_merges) + " vertex copies merged back, " +
                       std::to_string(rep.repair_flips) + " faces turned back, " +
                       std::to_string(rep.repair_stored_faces) + " faces stored as they are";
    if (rep.repair_repeated_faces) what += ", " + std::to_string(rep.repair_repeated_faces) + " faces repeating others";
    if (rep.repair_detached_faces) what += ", " + std::to_string(rep.repair_detached_faces) + " faces cut loose";
    warn(in + ": not a clean manifold (" + rep.repair_reason + "); coded exactly as manifold pieces (format " +
         std::to_string(rep.format) + ": " + what + "); --strict refuses such input");
  }
  return std::move(enc).value();
}

constexpr uintmax_t kLongJobBytes = 32u << 20;  // inputs from which the progress line is shown
bool g_progress = false;                         // --progress: show it for every job, anywhere

// The progress line for a single-file job (progress.h): for long jobs on a terminal, or asked.
bool show_progress(bool single_file, uintmax_t input_bytes, uintmax_t long_job) {
  return single_file && !g_quiet && (g_progress || (input_bytes >= long_job && isatty(fileno(stderr))));
}

uintmax_t file_size_or_0(const std::string& path) {
  std::error_code ec;
  const uintmax_t n = fs::file_size(path, ec);
  return ec ? 0 : n;
}

cli::BatchResult compress_file(const std::string& in, std::string out, bool force, const EncodeOptions& opt,
                               bool show_stages) {
  if (out.empty()) out = is_stdio(in) ? "-" : default_output(in, ".qz");
  refuse_binary_to_terminal(out);
  cli::BatchResult r;
  r.in_bytes = is_stdio(in) ? 0 : file_size_or_0(in);
  cli::Progress progress(show_progress(show_stages, r.in_bytes, kLongJobBytes));
  const std::string name = display_name(in), out_name = display_name(out, true);
  progress.stage("reading " + name, 0);
  EncodeReport rep;
  std::vector<uint8_t> enc;
  uint64_t vertices = 0, faces = 0;
  bool read_by_parts = false;
  {
    io::FileBytes bytes = load_bytes(in);
    // A large binary PLY whose faces come in compact runs: read and coded run by run.
    std::string why;
    auto in_parts = io::looks_like_ply(bytes.text())
                        ? cli::compress_ply_in_parts(bytes, opt, rep, vertices, faces,
                                                     [&](double f) { progress.set_fraction(f); }, &why)
                        : std::nullopt;
    if (in_parts) {
      enc = std::move(*in_parts);
      read_by_parts = true;
    } else {
      io::MeshFile obj = parse_mesh_or_fail(bytes, name, &progress);
      bytes = io::FileBytes();  // (no mapping is held while the output is written)
      progress.stage("compressing " + std::to_string(obj.mesh.face_count()) + " faces");
      EncodeOptions with_progress = opt;
      if (progress.on()) with_progress.on_part = [&](uint32_t done, uint32_t parts) { progress.set_fraction(double(done) / parts); };
      enc = encode_or_fail(name, obj, with_progress, rep);
      vertices = obj.mesh.vertex_count(), faces = obj.mesh.face_count();
    }
  }
  progress.stage("writing " + out_name);
  write_out(out, as_text(enc), force);
  progress.done();
  r.ok = true, r.out_bytes = enc.size(), r.vertices = vertices, r.faces = faces;
  if (!g_quiet && show_stages)
    std::fprintf(report_stream(out), "%s -> %s: %zu vertices, %zu faces, %zu bytes (format %u; connectivity %zu B = "
                "%.3f bpv, geometry %zu B)%s\n",
                name.c_str(), out_name.c_str(), size_t(vertices), size_t(faces),
                rep.bytes_total, rep.format, rep.bytes_connectivity,
                bpv(rep.bytes_connectivity, vertices), rep.bytes_geometry,
                rep.format == 4   ? (", " + std::to_string(rep.flips) + " flips").c_str()
                : rep.parts ? (", in " + std::to_string(rep.parts) + " parts" + (read_by_parts ? ", read part by part" : "")).c_str()
                            : "");
  return r;
}

// Writes `out` part by part (part_writers.h: PLY at offsets, OBJ in part order) as
// run(sink) hands the parts over: decode_parts() of the whole stream, or a StreamDecoder fed
// as the bytes arrive. A write failure is thrown; a decoding failure returns run's message and
// leaves `out` untouched (the temporary file goes with `file`). On success fills r's counts.
template <class Run>
std::optional<std::string> write_part_by_part(const std::string& out, bool force, bool ply, cli::Progress& progress,
                                              cli::BatchResult& r, Run&& run) {
  io::PartialFile file;
  if (!is_stdio(out))
    if (auto s = file.open(out, force)) throw Failure{s->message};
  cli::PlyPartWriter ply_writer(file, progress);
  cli::ObjPartWriter obj_writer(is_stdio(out) ? nullptr : &file, progress);
  PartSink& writer = ply ? static_cast<PartSink&>(ply_writer) : obj_writer;
  const std::string& error = ply ? ply_writer.error() : obj_writer.error();
  if (std::optional<std::string> failure = run(writer)) {
    if (!error.empty()) throw Failure{out + ": " + error};
    return failure;
  }
  if (is_stdio(out)) {
    write_out(out, obj_writer.text(), force);
  } else if (auto s = file.commit()) {
    throw Failure{s->message};
  }
  // (From a StreamDecoder the totals have no counts: the OBJ writer counts what it wrote.)
  const StreamTotals& totals = ply ? ply_writer.totals() : obj_writer.seen();
  r.ok = true, r.vertices = totals.vertices, r.faces = totals.faces;
  r.out_bytes = ply ? ply_writer.bytes() : obj_writer.bytes();
  return std::nullopt;
}

cli::BatchResult decompress_file(const std::string& in, std::string out, bool force, bool show_stages,
                                 unsigned threads = 1) {
  if (out.empty()) out = is_stdio(in) ? "-" : default_output(in, ".obj");
  const std::string name = display_name(in), out_name = display_name(out, true);
  cli::BatchResult r;
  r.in_bytes = is_stdio(in) ? 0 : file_size_or_0(in);
  cli::Progress progress(show_progress(show_stages, r.in_bytes, kLongJobBytes / 16));
  progress.stage("decompressing " + name);
  DecodeOptions decoding;
  decoding.threads = threads;
  const bool ply = fs::path(out).extension() == ".ply" && !is_stdio(out);  // standard output takes OBJ text
  auto done = [&] {
    progress.done();
    if (!g_quiet && show_stages)
      std::fprintf(report_stream(out), "%s -> %s: %zu vertices, %zu faces\n", name.c_str(), out_name.c_str(), r.vertices,
                   r.faces);
    return r;
  };
  io::FileBytes bytes;
  if (is_stdio(in) && !ply) {  // (a PLY header needs the counts, which come with the last part)
    // Standard input to OBJ, decoded while it arrives (a download piped in): each part goes to
    // the output as soon as its sections are in. The bytes are kept as well (a few percent of
    // the mesh): whether the mesh needs the whole stream (attributes, metadata, colours, a
    // repair: sections after the parts) shows only at its end, and then, or on any error, they
    // are decoded whole below, which also names the error.
    const auto failure = write_part_by_part(out, force, false, progress, r, [&](PartSink& sink) {
      StreamDecoder decoder(sink, decoding);
      bool failed = false;
      bytes = io::FileBytes(
          read_stdin([&](std::span<const uint8_t> piece) { failed = failed || decoder.feed(piece).has_value(); }));
      failed = failed || decoder.finish().has_value();
      return failed ? std::optional<std::string>("") : std::nullopt;
    });
    if (!failure) {
      r.in_bytes = bytes.size();
      return done();
    }
  } else {
    // Mapped: no copy (a fresh buffer for a 2.3 MB stream took 5 of the 130 ms of its
    // decompression to PLY on two threads, all before they start).
    bytes = load_bytes(in);
  }
  if (decodes_in_parts(bytes.bytes())) {  // positions and faces only: part by part, a few parts in memory
    const auto failure = write_part_by_part(out, force, ply, progress, r, [&](PartSink& sink) {
      auto s = decode_parts(bytes.bytes(), sink, decoding);
      return s ? std::optional<std::string>(s->message) : std::nullopt;
    });
    if (failure) throw Failure{name + ": " + *failure};
    return done();
  }
  auto mesh = decode(bytes.bytes(), decoding);
  if (!mesh.ok()) throw Failure{name + ": " + mesh.status().message};
  if (ply)
    for (size_t f = 0; f < mesh.value().face_count(); ++f)
      if (mesh.value().face_degree(f) > 255) throw Failure{out + ": a face has more than 255 corners; write OBJ"};
  progress.stage("writing " + out_name);
  std::string dropped;
  const std::string text = ply ? io::write_ply(mesh.value(), &dropped, threads) : io::write_obj(mesh.value());
  if (!dropped.empty()) warn(out + ": PLY cannot hold these " + dropped + "; they are left out (write .obj to keep them)");
  write_out(out, text, force);
  r.ok = true, r.out_bytes = text.size(), r.vertices = mesh.value().vertex_count(), r.faces = mesh.value().face_count();
  return done();
}

// Every mesh file of a folder (OBJ, PLY; or .qz), in parallel, into out_dir (default: the
// same folder), with a summary table; exit 1 if any file failed, each failure named.
int cmd_batch(bool compressing, const std::string& dir, std::string out_dir, bool force, const EncodeOptions& opt,
              unsigned threads) {
  if (out_dir.empty()) out_dir = dir;
  if (fs::exists(out_dir) && !fs::is_directory(out_dir))
    throw Failure{out_dir + ": the input is a folder, so -o must name a folder"};
  const auto jobs = compressing ? cli::batch_jobs(dir, out_dir, {".obj", ".ply"}, ".qz")
                                : cli::batch_jobs(dir, out_dir, {".qz"}, ".obj");
  if (jobs.empty()) throw Failure{dir + ": no " + std::string(compressing ? ".obj or .ply" : ".qz") + " files in this folder"};
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  const bool progress = !g_quiet && isatty(fileno(stderr));
  const auto results = cli::run_batch(jobs, threads, progress, [&](const cli::BatchJob& j) {
    std::error_code ec;
    fs::create_directories(j.out.parent_path(), ec);
    try {
      return compressing ? compress_file(j.in.string(), j.out.string(), force, opt, false)
                         : decompress_file(j.in.string(), j.out.string(), force, false);
    } catch (const Failure& f) {
      cli::BatchResult r;
      r.error = f.message;
      return r;
    }
  });
  if (!g_quiet) cli::print_batch_summary(stdout, jobs, results);
  int failed = 0;
  for (const auto& r : results)
    if (!r.ok) ++failed, std::fprintf(stderr, "quadzip: error: %s\n", r.error.c_str());
  if (failed) std::fprintf(stderr, "quadzip: error: %d of %zu files failed\n", failed, jobs.size());
  return failed ? 1 : 0;
}

int cmd_compress(const std::string& in, const std::string& out, bool force, const EncodeOptions& opt,
                 unsigned threads) {
  if (fs::is_directory(in)) return cmd_batch(true, in, out, force, opt, threads);
  EncodeOptions parallel = opt;  // one file: its parts at once
  parallel.threads = threads;
  compress_file(in, out, force, parallel, true);
  return 0;
}

int cmd_decompress(const std::string& in, const std::string& out, bool force, unsigned threads) {
  if (fs::is_directory(in)) return cmd_batch(false, in, out, force, {}, threads);
  quadzip::cli::share_one_heap();
  decompress_file(in, out, force, true, threads);
  return 0;
}

int cmd_verify(const std::string& path, const EncodeOptions& opt) {
  const io::FileBytes bytes = load_bytes(path);
  const std::string in = display_name(path);
  io::MeshFile obj = parse_mesh_or_fail(bytes, in);
  const size_t obj_bytes = bytes.size();
  EncodeReport rep;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<uint8_t> enc = encode_or_fail(in, obj, opt, rep);
  auto t1 = std::chrono::steady_clock::now();
  auto dec = decode(enc);
  auto t2 = std::chrono::steady_clock::now();
  if (!dec.ok()) throw Failure{in + ": decoding our own stream failed: " + dec.status().message};
  // Quantized: each coordinate within the guaranteed half step (plus float32 rounding of the
  // decoded value).
  float extent = 0;
  for (float x : obj.mesh.positions) extent = std::max(extent, std::fabs(x));
  const double tolerance = rep.max_error > 0 ? rep.max_error + 2 * double(extent) * 0x1p-24 : 0;
  double measured = 0;
  if (auto diff = io::compare_roundtrip(obj.mesh, dec.value(), rep, tolerance, &measured))
    throw Failure{in + ": round trip differs: " + *diff};
  const size_t nv = obj.mesh.vertex_count();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  if (opt.quantization_bits)
    std::printf("%s: same faces after round trip, positions quantized to %u bits (%zu vertices, "
                "%zu faces)\n  max error %.6g (bound %.6g: half a step, plus the rounding to float32; %.3g of the largest side)\n",
                in.c_str(), opt.quantization_bits, nv, obj.mesh.face_count(), measured,
                rep.max_error, rep.max_error * 2 * double((1u << opt.quantization_bits) - 1) > 0
                    ? measured / (rep.max_error * 2 * double((1u << opt.quantization_bits) - 1)) : 0.0);
  else
    std::printf("%s: identical after round trip (%zu vertices, %zu faces)\n", in.c_str(), nv,
                obj.mesh.face_count());
  std::printf("  OBJ %zu B -> qz %zu B (%.2fx smaller), format %u\n", obj_bytes, rep.bytes_total,
              rep.bytes_total ? double(obj_bytes) / double(rep.bytes_total) : 0.0, rep.format);
  std::printf("  connectivity %zu B = %.3f bits/vertex; geometry %zu B = %.1f bits/vertex\n",
              rep.bytes_connectivity, bpv(rep.bytes_connectivity, nv), rep.bytes_geometry,
              bpv(rep.bytes_geometry, nv));
  if (rep.bytes_attributes)
    std::printf("  corner attributes %zu B (%zu texture coordinates%s, %zu normals%s, %zu corners)\n", rep.bytes_attributes,
                obj.mesh.texcoords.size() / 2,
                rep.texcoord_bits ? (" at " + std::to_string(rep.texcoord_bits) + " bits, max error " + std::to_string(rep.texcoord_max_error)).c_str() : "",
                obj.mesh.normals.size() / 3,
                rep.normal_bits ? (" at " + std::to_string(rep.normal_bits) + " bits, max error " + std::to_string(rep.normal_max_error)).c_str() : "",
                obj.mesh.face_indices.size());
  std::printf("  encode %.2f ms, decode %.2f ms\n", ms(t0, t1), ms(t1, t2));
  return 0;
}

// The topology report of a mesh file; for one that is not a clean manifold, one encode says
// whether it is messy (coded as manifold pieces plus edits) or not codable, naming the problem.
void print_mesh_info(const std::string& path, const io::FileBytes& bytes, bool json) {
  io::MeshFile obj = parse_mesh_or_fail(bytes, path);
  const TopologyReport r = analyze(obj.mesh);
  if (json) {
    io::JsonObject degrees;
    for (auto [d, n] : r.degree_histogram) degrees.add(std::to_string(d), uint64_t{n});
    std::string genus;
    for (double g : r.component_genus) genus += (genus.empty() ? "" : ", ") + io::json_number(g, 6);
    io::JsonObject o;
    o.add("file", path).add("kind", "mesh").add("vertices", r.vertices).add("referenced_vertices", r.referenced_vertices);
    o.add("faces", r.faces).add("edges", r.edges).add("face_degrees", degrees).add("components", r.components);
    o.add("boundary_loops", r.boundary_loops).add("euler_characteristic", r.euler_characteristic);
    o.add("genus", r.genus).raw("component_genus", "[" + genus + "]");
    o.add("non_manifold_edges", r.non_manifold_edges).add("non_manifold_vertices", r.non_manifold_vertices);
    o.add("inconsistent_edges", r.inconsistent_edges).add("degenerate_faces", r.degenerate_faces);
    o.add("texcoords", obj.texcoords).add("normals", obj.normals).add("codec_ready", r.codec_ready);
    std::printf("%s\n", o.str().c_str());
    return;
  }
  std::printf("%s\n  vertices %zu (%zu referenced), faces %zu, edges %zu\n", path.c_str(),
              r.vertices, r.referenced_vertices, r.faces, r.edges);
  std::printf("  face degrees:");
  for (auto [d, n] : r.degree_histogram) std::printf(" %u:%zu", d, n);
  std::printf("\n  components %zu, boundary loops %zu, Euler characteristic %lld, genus %g\n",
              r.components, r.boundary_loops, r.euler_characteristic, r.genus);
  if (r.components > 1 && r.components <= 16) {
    std::printf("  genus per component:");
    for (double g : r.component_genus) std::printf(" %g", g);
    std::printf("\n");
  }
  std::printf("  non-manifold edges %zu, non-manifold vertices %zu, inconsistently oriented "
              "edges %zu, degenerate faces %zu\n",
              r.non_manifold_edges, r.non_manifold_vertices, r.inconsistent_edges,
              r.degenerate_faces);
  if (r.codec_ready) {
    std::printf("  codec: ready (a clean manifold: quadzip compress codes it directly)\n");
  } else {
    EncodeReport rep;
    auto enc = encode(obj.mesh, {}, &rep);
    const bool fixable = enc.ok();
    Status why = fixable ? Status{Error::kCorrupt, rep.repair_reason, rep.repair_face} : enc.status();
    std::printf("  codec: %s: %s\n", fixable ? "messy" : "not ready", mesh_failure(path, obj, why).message.c_str());
    if (fixable)
      std::printf("  (quadzip compress codes it exactly as manifold pieces plus edits; --strict refuses it)\n");
  }
}

void print_metadata_line(const StreamInfo& s) {
  if (s.bytes_metadata)
    std::printf("  OBJ metadata: %zu B (%llu object/group/material tags, %llu mtllib lines; in the container bytes)\n",
                s.bytes_metadata, (unsigned long long)s.face_tags, (unsigned long long)s.material_libraries);
  if (s.colors)
    std::printf("  vertex colours: %zu B, %s (in the container bytes)\n", s.bytes_colors, s.color_coding.c_str());
  if (s.split_copies)
    std::printf("  coded welded: %llu vertices repeat an earlier one's position (split per face or seam), restored "
                "by a split section\n",
                (unsigned long long)s.split_copies);
  if (s.face_list)
    std::printf("  messy input coded as its faces as they are (a face list, in the input's vertex and face order: "
                "smaller than manifold pieces plus edits)\n");
  if (s.repaired)
    std::printf("  messy input restored by %llu vertex merges, %llu face turns, %llu stored faces, %llu repeated faces\n",
                (unsigned long long)s.repair_merges, (unsigned long long)s.repair_flips,
                (unsigned long long)s.repair_stored_faces, (unsigned long long)s.repair_repeated_faces);
}

// The corner-attribute section: its bytes, then per table its size, bytes and coding.
void print_attribute_lines(const StreamInfo& s) {
  if (!s.bytes_attributes) return;
  std::printf("  corner attributes: %zu B\n", s.bytes_attributes);
  if (!s.texcoord_coding.empty())
    std::printf("    texture coordinates %llu, %zu B: %s\n", (unsigned long long)s.texcoords, s.bytes_texcoords,
                s.texcoord_coding.c_str());
  if (!s.normal_coding.empty())
    std::printf("    normals %llu, %zu B: %s\n", (unsigned long long)s.normals, s.bytes_normals, s.normal_coding.c_str());
}

void print_stream_info(const std::string& path, std::span<const uint8_t> bytes, bool json) {
  auto info = inspect(bytes);
  if (!info.ok()) throw Failure{path + ": " + info.status().message};
  const StreamInfo& s = info.value();
  const bool v1 = s.format_major == 1;
  if (json) {
    std::printf("%s\n", io::stream_info_json(s, path).c_str());
    return;
  }
  if (s.method == Method::kDelaunay2D) {
    std::printf("%s: quadzip format %u.%u (delaunay2d)\n  vertices %llu, triangles %llu, border loops %llu, "
                "flips %llu in %llu rounds\n  bytes: total %zu = container %zu + connectivity %zu (%.3f bpv) + "
                "geometry %zu\n  geometry: %s\n",
                path.c_str(), s.format_major, s.format_minor, (unsigned long long)s.vertices,
                (unsigned long long)s.faces, (unsigned long long)s.holes, (unsigned long long)s.flips,
                (unsigned long long)s.rounds, s.bytes_total, s.bytes_container, s.bytes_connectivity,
                bpv(s.bytes_connectivity, s.vertices), s.bytes_geometry, describe_geometry(s).c_str());
    print_attribute_lines(s);
    print_metadata_line(s);
    return;
  }
  std::printf("%s: quadzip format %u.%u\n  vertices %llu, faces %llu (%llu quads), holes %llu, components "
              "%llu%s\n  bytes: total %zu = container %zu + connectivity %zu (%.3f bpv) + geometry "
              "%zu\n  connectivity: opcodes %.1f, holes %.1f, %s %.1f, headers %.1f%s\n",
              path.c_str(), s.format_major, s.format_minor, (unsigned long long)s.vertices,
              (unsigned long long)s.faces, (unsigned long long)(s.faces - s.polygons), (unsigned long long)s.holes,
              (unsigned long long)s.components,
              v1        ? (", handle records " + std::to_string(s.handles)).c_str()
              : s.parts ? (", in " + std::to_string(s.parts) + " parts (their cut borders count as holes)").c_str()
                        : "",
              s.bytes_total,
              s.bytes_container, s.bytes_connectivity, bpv(s.bytes_connectivity, s.vertices),
              s.bytes_geometry, s.bytes_opcodes, s.bytes_holes, v1 ? "handles" : "pin/target tokens",
              s.bytes_aux, s.bytes_headers, v1 ? "" : " (estimated from the model's probabilities)");
  std::printf("  geometry: %s\n", describe_geometry(s, true).c_str());
  print_attribute_lines(s);
  print_metadata_line(s);
}

int cmd_info(const std::string& path, bool json) {
  const io::FileBytes file = load_bytes(path);
  if (file.text().starts_with("QZIP"))
    print_stream_info(display_name(path), file.bytes(), json);
  else
    print_mesh_info(display_name(path), file, json);
  return 0;
}

int cmd_quadify(const std::string& in, std::string out, bool force) {
  if (out.empty()) out = is_stdio(in) ? "-" : fs::path(in).replace_extension(".quad.obj").string();
  io::MeshFile obj = load_obj(in);
  auto q = quadify(obj.mesh);
  if (!q.ok()) throw mesh_failure(display_name(in), obj, q.status());
  write_out(out, io::write_obj(q.value()), force);
  if (!g_quiet)
    std::fprintf(report_stream(out), "%s -> %s: %zu faces -> %zu quads, %zu -> %zu vertices\n",
                display_name(in).c_str(), display_name(out, true).c_str(),
                obj.mesh.face_count(), q.value().face_count(), obj.mesh.vertex_count(),
                q.value().vertex_count());
  return 0;
}

int cmd_export_thesis(const std::string& path, const std::string& dir, bool force) {
  io::MeshFile obj = load_obj(path);
  const std::string in = display_name(path);
  EncodeReport rep;
  auto enc = encode(obj.mesh, {}, &rep);
  if (!enc.ok()) throw mesh_failure(in, obj, enc.status());
  auto files = thesis_files(obj.mesh);
  if (!files.ok()) throw mesh_failure(in, obj, files.status());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Failure{dir + ": cannot create folder: " + ec.message()};
  std::string vertices;
  char buf[96];
  for (uint32_t v : rep.vertex_order) {
    const float* p = &obj.mesh.positions[3 * size_t{v}];
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g\n", p[0], p[1], p[2]);
    vertices += buf;
  }
  write_out(dir + "/codes", files.value().codes, force);
  write_out(dir + "/handles", files.value().handles, force);
  write_out(dir + "/vertices", vertices, force);
  if (!g_quiet) std::printf("wrote %s/codes, %s/handles, %s/vertices\n", dir.c_str(), dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace

// A path check that also lets "-" (standard input) through.
CLI::Validator kFileOrStdin(const CLI::Validator& exists) {
  return CLI::Validator(
      [exists](std::string& path) { return path == "-" ? std::string() : exists(path); }, exists.get_description());
}

int main(int argc, char** argv) {
  quadzip::cli::use_huge_pages(argv);
  std::signal(SIGBUS, on_bus_error);
  CLI::App app{
      "quadzip: lossless compression of quad meshes (thesis chapter 4: Edge Table, quad\n"
      "conquest with opcodes Q1..Q13). Format " + std::to_string(kFormatMajor) +
      " (default) decodes the connectivity forward and\n"
      "range-codes the opcodes by the degrees of the face's vertices, and predicts positions\n"
      "from the quads around them (mirror-symmetric halves as copies; on large meshes the\n"
      "residuals from static tables, which decode faster); --format 1 writes the\n"
      "thesis's own stream (4-bit opcodes, handle records, Wrap&Zip decoding).\n\n"
      "  quadzip compress mesh.obj -o mesh.qz      compress an OBJ mesh (lossless)\n"
      "  quadzip compress -q 14 mesh.obj           quantize positions to 14 bits (lossy)\n"
      "  quadzip decompress mesh.qz -o back.obj    restore it\n"
      "  cat m.obj | quadzip compress - | quadzip decompress - > back.obj\n"
      "                                            - is standard input / output\n"
      "  quadzip compress scans/ -o packed/        every .obj/.ply of a folder, on all cores\n"
      "  quadzip verify mesh.obj                   round trip in memory, compare, print sizes\n"
      "  quadzip info mesh.obj | mesh.qz [--json]  topology report, or stream facts\n"
      "  quadzip quadify tris.obj -o quads.obj     thesis 4.1.1: any polygons -> quads\n\n"
      "Lossless: every face comes back as the same oriented cycle of vertices and every\n"
      "position bit for bit (float32); unused vertices are kept. The vertex order and the\n"
      "face order change (the decoder's conquest order), and each face may start at another\n"
      "corner. With -q BITS positions are quantized instead (each coordinate within half a\n"
      "step of BITS bits on the bounding box's largest side).\n"
      "OBJ texture coordinates (vt) and normals (vn) come back exactly, per corner, seams\n"
      "included (the vt/vn tables in order of first use), and so do mtllib lines, each\n"
      "face's object, group, material and smoothing group (o, g, usemtl, s), and vertex\n"
      "colours (PLY red/green/blue, OBJ `v x y z r g b`).\n"
      "Any polygon mesh: quads are the cheap case; triangles and n-gons need the default format.\n"
      "Messy input (non-manifold edges or vertices, inconsistently oriented faces, faces that\n"
      "repeat a vertex) is coded exactly too, as manifold pieces plus the few edits that\n"
      "restore it (a repair section; a warning names the first problem); --strict refuses it,\n"
      "naming the first offending face, edge or vertex.\n\n"
      "--method delaunay2d (format 4, thesis chapter 5) is for flat triangle meshes: a planar\n"
      "mesh (all z equal) or a 2.5D terrain / height field (TIN: triangulated in x,y, each\n"
      "vertex carrying its own z). It stores the vertices (border loops first) and the edge\n"
      "flips that turn the mesh into the constrained Delaunay triangulation of its vertices, so\n"
      "a Delaunay mesh costs almost nothing. x and y must sit exactly on a decimal or binary\n"
      "grid of at most 2^28 steps (e.g. files written with fixed decimals), or use -q BITS\n"
      "(at most 28); otherwise, or if the mesh needs too many flips, the default polygon coder\n"
      "is used and a warning says why. Refused with the problem named: non-triangles,\n"
      "duplicate (x,y) points, zero-area (vertical) faces, folds and overhangs (mixed\n"
      "orientation), overlaps, non-manifold edges or vertices. Renumbered: vertices come back\n"
      "as border loops, then interior vertices in a space-filling-curve order, then unused\n"
      "ones; triangles in the decoder's order, each the same oriented cycle.\n\n"
      "Environment: QUADZIP_NO_HUGE_PAGES=1 stops the CLI from re-executing itself with glibc's\n"
      "huge-page tunable (which halves the time of large jobs where the kernel's transparent\n"
      "huge pages are set to madvise)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("quadzip ") + quadzip::version() + " (writes format " +
                                        std::to_string(kFormatMajor) + "." + std::to_string(kFormatMinor) + ")");
  app.add_flag("-q,--quiet", g_quiet, "print nothing but errors");
  app.add_flag("--progress", g_progress,
               "show the progress line (stage, bar, seconds) on stderr for every single-file job; by "
               "default it is shown for inputs over 32 MB (compress) or 2 MB (decompress) on a terminal");
  std::string in, out, dir;
  bool force = false, json = false;

  EncodeOptions opt;
  std::string residual_name = "auto", method_name = "polygon", format_name = std::to_string(kFormatMajor);
  const std::map<std::string, uint32_t> formats{
      {std::to_string(kFormatMajor), kFormatMajor}, {"1", kThesisFormat}, {"thesis", kThesisFormat}};
  auto* c = app.add_subcommand("compress", "OBJ -> .qz");
  c->add_option("--format", format_name,
                std::to_string(kFormatMajor) +
                    " (default): entropy-coded connectivity and positions; 1 or thesis: the thesis's stream "
                "(4-bit opcodes, handle records, Wrap&Zip decoding, raw float32 positions; clean quad meshes only)")
      ->check(CLI::IsMember(formats, CLI::ignore_case));
  // Enum options are read as names and mapped after parsing: CLI11 would print these one-byte
  // enums' values as characters (a NUL cut its messages short).
  const std::map<std::string, ResidualCoding> residual_codings{
      {"auto", ResidualCoding::kAuto}, {"adaptive", ResidualCoding::kAdaptive}, {"tables", ResidualCoding::kTables}};
  c->add_option("--residuals", residual_name,
                "how the default format codes position residuals: auto (default): static tables from 65,536 vertices "
                "up where they cost at most 1 % more, adaptive models otherwise; tables: always (positions "
                "decode about twice as fast, a few hundred bytes of tables); adaptive: never (the smallest files)")
      ->check(CLI::IsMember(residual_codings, CLI::ignore_case));
  unsigned threads = 0;
  c->add_option("input", in, "input OBJ or PLY (a quad-dominant polygon mesh; - for standard input), or a folder: "
                             "every .obj and .ply below it, in parallel, with a summary table")
      ->required()
      ->check(kFileOrStdin(CLI::ExistingPath));
  c->add_option("-o,--output", out, "output .qz, - for standard output (default: input with .qz; standard output "
                                    "when the input is -); for a folder, the output folder (default: next to each input)");
  c->add_option("--threads", threads, "threads (default: all cores): a large mesh's parts coded at once, or in "
                                      "folder mode files at once; the output is the same for every count")
      ->check(CLI::Range(1, 1024));
  c->add_option("-q,--quantize", opt.quantization_bits,
                "quantize positions to BITS (1..30) on the bounding box's largest side; each "
                "coordinate moves at most half a step. Default: lossless")
      ->check(CLI::Range(1, 30));
  c->add_option("--quantize-uv", opt.texcoord_bits,
                "quantize texture coordinates to BITS (1..30) on their bounding box's largest side; each moves at "
                "most half a step: for UVs in [0, 1], 2048 / (2^BITS - 1) texels of a 4096 texture (0.5 at 12 bits). "
                "Default: lossless")
      ->check(CLI::Range(1, 30));
  c->add_option("--quantize-normal", opt.normal_bits,
                "quantize normals to BITS (1..30) per side of the octahedral square (decoded at unit length); a "
                "decoded normal is within 256 / 2^BITS degrees of the input's direction (1 at 8 bits, 0.25 at 10). "
                "Default: lossless")
      ->check(CLI::Range(1, 30));
  c->add_option("--quantize-color", opt.color_bits,
                "quantize vertex colours to 8 bits per channel: colours in [0, 1] become k / 255 (each moves at most "
                "1/510), byte-scale colours whole numbers 0..255 (Draco and glTF keep them so). Default: lossless")
      ->check(CLI::IsMember({8u}));
  c->add_option("--part-faces", opt.part_faces,
                 "faces per part: a mesh of more than twice as many is coded in parts that encode and decode "
                 "in parallel, for about 1 % more bytes (default: " + std::to_string(kDefaultPartFaces) + "; 0: never). "
                 "A binary PLY whose faces come in compact runs of this many (as decompress writes a stream in "
                 "parts) is read and coded run by run, in a fraction of the memory");
  c->add_flag("-f,--force", force, "overwrite an existing output");
  bool strict = false;
  c->add_flag("--strict", strict,
              "refuse messy input (non-manifold edges or vertices, inconsistent orientation, faces repeating a "
              "vertex) naming the first offending element, instead of coding it exactly as manifold pieces (a repair section)");
  const std::map<std::string, Method> methods{{"polygon", Method::kPolygon}, {"delaunay2d", Method::kDelaunay2D}};
  c->add_option("--method", method_name,
                "polygon (default): any quad-dominant polygon mesh; delaunay2d: a planar or 2.5D "
                "(terrain) triangle mesh by constrained-Delaunay flips (see below)")
      ->check(CLI::IsMember(methods, CLI::ignore_case));
  auto* d = app.add_subcommand("decompress", ".qz -> OBJ");
  d->add_option("input", in, "input .qz (- for standard input), or a folder: every .qz below it, in parallel")
      ->required()
      ->check(kFileOrStdin(CLI::ExistingPath));
  d->add_option("-o,--output", out, "output OBJ, or binary PLY if it ends in .ply, - for OBJ on standard output "
                                    "(default: input with .obj; standard output when the input is -); for a folder, "
                                    "the output folder");
  d->add_option("--threads", threads, "threads (default: all cores): a stream's parts decoded at once, or in "
                                      "folder mode files at once")
      ->check(CLI::Range(1, 1024));
  d->add_flag("-f,--force", force, "overwrite an existing output");
  auto* v = app.add_subcommand("verify", "compress and decompress in memory; exit 0 only if identical");
  v->add_option("input", in, "input OBJ or PLY (- for standard input)")->required()->check(kFileOrStdin(CLI::ExistingFile));
  v->add_option("--format", format_name, "format to round-trip through (9, or 1 / thesis)")
      ->check(CLI::IsMember(formats, CLI::ignore_case));
  v->add_option("--residuals", residual_name, "as for compress")->check(CLI::IsMember(residual_codings, CLI::ignore_case));
  v->add_flag("--strict", strict, "as for compress");
  v->add_option("--quantize-uv", opt.texcoord_bits, "as for compress")->check(CLI::Range(1, 30));
  v->add_option("--quantize-normal", opt.normal_bits, "as for compress")->check(CLI::Range(1, 30));
  v->add_option("--quantize-color", opt.color_bits, "as for compress")->check(CLI::IsMember({8u}));
  v->add_option("--method", method_name, "polygon (default) or delaunay2d, as for compress")
      ->check(CLI::IsMember(methods, CLI::ignore_case));
  v->add_option("-q,--quantize", opt.quantization_bits,
                "round-trip with positions quantized to BITS; prints the largest error measured")
      ->check(CLI::Range(1, 30));
  auto* i = app.add_subcommand("info", "topology report of a mesh, or the facts of a .qz");
  i->add_option("file", in, "OBJ, PLY or .qz (- for standard input)")->required()->check(kFileOrStdin(CLI::ExistingFile));
  i->add_flag("--json", json, "one JSON object on stdout");
  auto* qf = app.add_subcommand(
      "quadify", "the thesis's 4.1.1 conversion: every face becomes quads joining its centre to its "
                 "edge midpoints (V+E+F vertices, sum of degrees quads)");
  qf->add_option("input", in, "input OBJ or PLY (any polygons; - for standard input)")
      ->required()
      ->check(kFileOrStdin(CLI::ExistingFile));
  qf->add_option("-o,--output", out, "output OBJ (default: input with .quad.obj; - or standard input: standard output)");
  qf->add_flag("-f,--force", force, "overwrite an existing output");
  auto* t = app.add_subcommand("export-thesis",
                               "write the thesis's ASCII files (4.7.1): DIR/codes, DIR/handles, DIR/vertices");
  t->add_option("input", in, "input OBJ or PLY (- for standard input)")->required()->check(kFileOrStdin(CLI::ExistingFile));
  t->add_option("dir", dir, "output folder")->required();
  t->add_flag("-f,--force", force, "overwrite existing files");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "quadzip: error: %s\nRun `quadzip --help` for usage.\n", e.what());
    return 2;
  }
  opt.repair = !strict;
  auto lower = [](std::string x) {
    for (char& ch : x) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    return x;
  };
  opt.residual_coding = residual_codings.at(lower(residual_name));
  opt.method = methods.at(lower(method_name));
  opt.format = formats.at(lower(format_name));
  try {
    if (*c) return cmd_compress(in, out, force, opt, threads);
    if (*d) {
      quadzip::cli::keep_freed_blocks();
      return cmd_decompress(in, out, force, threads);
    }
    if (*v) return cmd_verify(in, opt);
    if (*i) return cmd_info(in, json);
    if (*t) return cmd_export_thesis(in, dir, force);
    if (*qf) return cmd_quadify(in, out, force);
  } catch (const Failure& f) {
    std::fprintf(stderr, "quadzip: error: %s\n", f.message.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quadzip: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
