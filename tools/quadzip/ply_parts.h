// `compress` of a large binary PLY part by part (quadzip::PartEncoder), where the file allows:
// positions and faces only, laid out as quadzip writes them (io::plain_binary_ply), faces in
// compact runs, as `quadzip decompress` writes a stream in parts (each run of part_faces faces
// uses at most half as many vertices as it has corners, few of them used by earlier runs; a
// shuffled file's first run uses nearly one per corner), and not --strict (which checks the
// whole mesh). Then the faces are read in place run by run and never held whole: memory is
// the positions and a few parts (1M quads on 2 threads: 58 MB at the peak against 136 MB
// parsed whole; docs/BENCHMARKS_THREADS.md).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "quadzip/io/files.h"
#include "quadzip/quadzip.h"

namespace quadzip::cli {

// The stream, or nullopt with *why set when the file should be parsed and coded whole
// instead (not such a file, faces not in runs, a part the strict coder refuses: the whole
// mesh's coder repairs it or names the problem by line).
std::optional<std::vector<uint8_t>> compress_ply_in_parts(const io::FileBytes& file, const EncodeOptions& options,
                                                          EncodeReport& report, uint64_t& vertices, uint64_t& faces,
                                                          const std::function<void(double)>& progress, std::string* why);

}  // namespace quadzip::cli
