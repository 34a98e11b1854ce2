#include "ply_parts.h"

#include <cmath>
#include <cstring>

#include "quadzip/io/ply.h"

namespace quadzip::cli {

// A compact run of D vertices has a border of about 4 sqrt(D) of them, and shares about half
// of it with the runs before (grown regions, as a stream in parts decodes: a 1M-quad torus's
// runs 0.7 % of their vertices, 230 of 33,000, against 4 sqrt(D) = 730; its 2M-triangle twin's
// 1.8 %). A stream coded whole decodes in its conquest order, whose runs after the first are
// ever thinner rings (2-5 % on borders, 8.9 % more bytes than regions grown afresh): once the
// runs so far share more than 4 sqrt(D) each on average, the file is coded whole.
constexpr double kMostCopiesPerRootVertex = 4;

std::optional<std::vector<uint8_t>> compress_ply_in_parts(const io::FileBytes& file, const EncodeOptions& options,
                                                          EncodeReport& report, uint64_t& vertices, uint64_t& faces,
                                                          const std::function<void(double)>& progress, std::string* why) {
  auto no = [&](std::string reason) -> std::optional<std::vector<uint8_t>> {
    *why = std::move(reason);
    return std::nullopt;
  };
  const std::optional<io::PlainPly> ply = io::plain_binary_ply(file.text());
  if (!ply) return no("not a binary PLY of positions and faces only");
  const uint32_t run = options.part_faces;
  if (run == 0 || ply->faces <= 2 * uint64_t{run} || ply->vertices >= 0xffffffffu)
    return no("not more than two parts' worth of faces");
  if (options.method != Method::kPolygon || options.format != kFormatMajor) return no("not the polygon method");
  // --strict refuses messy input, which part by part is seen only within each part (an edge
  // of three faces in three parts codes as it is): the whole mesh's coder checks it all.
  if (!options.repair) return no("--strict: checked as a whole");
  const uint8_t* bytes = file.bytes().data();
  const size_t size = file.size();
  const uint32_t nv = uint32_t(ply->vertices);
  // Runs of `run` faces in file order: each is in `offsets` and `corners` while fn(faces read
  // so far, the byte after them) runs; a message from fn or a truncated body stops them.
  std::vector<uint32_t> offsets{0}, corners;
  auto for_each_run = [&](auto&& fn) -> std::optional<std::string> {
    size_t at = ply->face_at;
    for (uint64_t f = 0; f < ply->faces; ++f) {
      if (at >= size) return "the faces run past the end of the file";
      const uint32_t n = bytes[at++];
      if (size - at < 4 * size_t{n}) return "the faces run past the end of the file";
      const size_t first = corners.size();
      corners.resize(first + n);
      std::memcpy(corners.data() + first, bytes + at, 4 * size_t{n});  // int or uint: the same bits
      at += 4 * size_t{n};
      offsets.push_back(uint32_t(corners.size()));
      if (offsets.size() - 1 < run && f + 1 < ply->faces) continue;
      if (auto e = fn(f + 1, at)) return e;
      offsets.assign(1, 0), corners.clear();
    }
    return std::nullopt;
  };
  // First every run is checked (a read of the faces, a few percent of the encode), so that a
  // file not in compact runs costs no coding before it is coded whole. seen: per vertex, the
  // last run that used it (+1), to count each run's distinct vertices.
  {
    std::vector<uint32_t> seen(nv, 0);
    uint32_t runs = 0;
    uint64_t copies = 0;
    double border_allowed = 0;
    size_t checked = ply->face_at;
    auto compact = [&](uint64_t, size_t at) -> std::optional<std::string> {
      file.release(checked, at);  // (read again from the file's cache to be coded)
      checked = at;
      ++runs;
      uint32_t distinct = 0;
      for (uint32_t v : corners)
        if (v < nv && seen[v] != runs) {
          copies += seen[v] != 0;  // a vertex an earlier run used: on a border between parts
          seen[v] = runs, ++distinct;
        }
      border_allowed += kMostCopiesPerRootVertex * std::sqrt(double(distinct));
      if (2 * uint64_t{distinct} > corners.size() || double(copies) > border_allowed)
        return "its faces are not in compact runs (by run " + std::to_string(runs) + ": " + std::to_string(distinct) +
               " vertices for " + std::to_string(corners.size()) + " corners, " + std::to_string(copies) +
               " on borders with earlier runs)";
      return std::nullopt;
    };
    if (auto e = for_each_run(compact)) return no(*e);
  }
  std::vector<float> positions(3 * size_t{nv});
  std::memcpy(positions.data(), bytes + ply->vertex_at, 12 * size_t{nv});
  file.release(ply->vertex_at, ply->face_at);
  PartEncoder encoder(positions, options);
  size_t released = ply->face_at;
  auto code = [&](uint64_t faces_read, size_t at) -> std::optional<std::string> {
    if (auto s = encoder.add(offsets, corners)) return s->message;
    file.release(released, at);
    released = at;
    if (progress) progress(double(faces_read) / double(ply->faces));
    return std::nullopt;
  };
  if (auto e = for_each_run(code)) return no(*e);
  auto stream = encoder.finish(&report);
  if (!stream.ok()) return no(stream.status().message);
  vertices = ply->vertices, faces = ply->faces;
  return std::move(stream).value();
}

}  // namespace quadzip::cli
