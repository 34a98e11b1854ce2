// Output files written part by part as decode_parts() hands the parts out, so that
// `decompress` holds a few parts of the mesh and its text instead of all of it:
//
//   binary PLY: each part's vertices and faces go to their offsets (the layout is fixed by the
//     counts in the header);
//   OBJ: each part's `v` lines, then its `f` lines, in part order (a face names vertices of its
//     part or earlier ones, so every index is defined before use). A stream of one part is
//     written exactly as io::write_obj() writes the whole mesh.
//
// Both format a part's bytes in prepare(), on the thread that decoded it (PLY also writes them
// there: its offsets are fixed), so that formatting runs on every decoding thread; part()
// follows the part order. Both write through an io::PartialFile (renamed into place when
// done, removed on failure); OBJ for standard output collects the text and leaves it to the
// caller, which writes it once at the end, so that a failure leaves nothing there either.
#pragma once

#include <mutex>
#include <string>
#include <vector>

#include "progress.h"
#include "quadzip/io.h"
#include "quadzip/quadzip.h"

namespace quadzip::cli {

class PlyPartWriter : public PartSink {
 public:
  PlyPartWriter(io::PartialFile& file, Progress& progress) : file_(file), progress_(progress) {}
  bool begin(const StreamTotals& t) override;
  bool prepare(const DecodedPart& d) override;
  bool part(const DecodedPart& d) override;
  const std::string& error() const { return error_; }
  const StreamTotals& totals() const { return totals_; }
  uint64_t bytes() const;

 private:
  bool put(uint64_t offset, std::string_view bytes);
  bool fail(const char* why);
  io::PartialFile& file_;
  Progress& progress_;
  StreamTotals totals_;
  std::string header_, error_;
  std::mutex error_lock_;
};

class ObjPartWriter : public PartSink {
 public:
  // file: where the text goes, or null to collect it in text().
  ObjPartWriter(io::PartialFile* file, Progress& progress) : file_(file), progress_(progress) {}
  bool begin(const StreamTotals& t) override;
  bool prepare(const DecodedPart& d) override;
  bool part(const DecodedPart& d) override;
  const std::string& error() const { return error_; }
  const StreamTotals& totals() const { return totals_; }
  // The vertices and faces of the parts written so far (from a StreamDecoder, totals() has
  // no counts).
  const StreamTotals& seen() const { return seen_; }
  uint64_t bytes() const { return written_; }
  const std::string& text() const { return buffer_; }

 private:
  io::PartialFile* file_;
  Progress& progress_;
  StreamTotals totals_, seen_;
  std::vector<std::string> texts_;  // per part, from prepare() until its part() (a few at a time)
  std::string buffer_, error_;
  uint64_t written_ = 0;
};

}  // namespace quadzip::cli
