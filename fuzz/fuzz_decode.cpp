// Fuzz target: decode arbitrary bytes. Anything decode() accepts must be a valid oriented
// 2-manifold polygon mesh (with a repair section or a face list: a mesh with valid indices); anything else an error with
// a message. Never a crash or a hang. decode_parts() and a StreamDecoder fed the bytes in
// pieces (their sizes from the input) accept the same streams and give the same faces.
#include <cstdint>
#include <algorithm>
#include <cstdlib>

#include <vector>

#include "core/crc32.h"
#include "quadzip/analysis.h"
#include "quadzip/quadzip.h"

namespace {

// Appends the parts' corners (the sink's promises checked: corners name vertices given so far).
struct Corners : quadzip::PartSink {
  std::vector<uint32_t> corners;
  uint64_t vertices = 0;
  bool begin(const quadzip::StreamTotals&) override { return true; }
  bool part(const quadzip::DecodedPart& p) override {
    if (p.first_vertex != vertices) std::abort();
    vertices += p.positions.size() / 3;
    for (uint32_t v : p.corners)
      if (v >= vertices) std::abort();
    corners.insert(corners.end(), p.corners.begin(), p.corners.end());
    return true;
  }
};

void decode_streamed(std::span<const uint8_t> in) {
  Corners whole, streamed;
  const bool whole_ok = !quadzip::decode_parts(in, whole).has_value();
  quadzip::StreamDecoder d(streamed);
  bool ok = true;
  const size_t piece = in.empty() ? 1 : 1 + in[in.size() / 2] % 61;
  for (size_t at = 0; at < in.size() && ok; at += piece)
    if (auto e = d.feed(in.subspan(at, std::min(piece, in.size() - at)))) ok = e->message.empty() ? (std::abort(), false) : false;
  if (ok) ok = !d.finish().has_value();
  if (ok != whole_ok || (ok && streamed.corners != whole.corners)) std::abort();
}

void decode_one(std::span<const uint8_t> in) {
  auto mesh = quadzip::decode(in);
  auto info = quadzip::inspect(in);
  if (mesh.ok() != info.ok()) std::abort();  // both parse the same stream
  if (!mesh.ok()) {
    if (mesh.status().message.empty()) std::abort();
    return;
  }
  const quadzip::TopologyReport r = quadzip::analyze(mesh.value());
  // A repair section restores messy input, a face list carries any faces, and split vertices
  // may be of either, so only their indices must be valid; so do parts, whose copies a forged
  // parts section may point at other vertices than their own (each part is checked, the
  // stitched whole is not: FORMAT.md 13); every other stream decodes to a mesh the strict
  // codec takes.
  const bool messy = info.value().repaired || info.value().face_list || info.value().split_copies || info.value().parts;
  if ((!messy && !r.codec_ready) || r.bad_indices || info.value().faces != mesh.value().face_count()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  decode_one({data, size});
  decode_streamed({data, size});
  // The same bytes with the header's CRC made to match, so that replays in ordinary builds
  // (which check the CRC) reach the decoders too.
  if (size >= 20) {
    std::vector<uint8_t> fixed(data, data + size);
    const uint32_t crc = quadzip::core::crc32(std::span(fixed).subspan(20));
    for (int i = 0; i < 4; ++i) fixed[16 + i] = uint8_t(crc >> (8 * i));
    decode_one(fixed);
    decode_streamed(fixed);
  }
  return 0;
}
