#include "repair/edits.h"

#include <algorithm>
#include <string>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"

namespace quadzip::repair {

namespace {

constexpr uint32_t kNone = 0xffffffffu;

// Turned faces come in patches (a component or a region exported the other way round), and
// copies in runs: each bit's model is chosen by the bits just before it. igl_truck's 1,157
// turned faces of 4,770 cost 61 B this way, 1,157 B as varint gaps (format 12).
struct Models {
  entropy::AdaptiveBit turned[4];
  entropy::AdaptiveBit copy[2];
  // Repeated faces: the gap to the previous one's face, whether turned, the rotation (as the
  // previous one's, or a gamma).
  entropy::AdaptiveGamma repeat_gap, rotation;
  entropy::AdaptiveBit repeat_turned[2], same_rotation, same_gap;
};

}  // namespace

std::vector<uint8_t> write_edits(const Edits& e, uint32_t faces, uint32_t vertices) {
  core::ByteWriter w;
  w.varint(e.flips.size());
  w.varint(e.merges.size());
  const size_t extra = e.extra_offsets.size() - 1;
  w.varint(extra);
  w.varint(e.repeats.size());
  for (size_t f = 0; f < extra; ++f) {
    w.varint(e.extra_offsets[f + 1] - e.extra_offsets[f]);
    for (uint32_t c = e.extra_offsets[f]; c < e.extra_offsets[f + 1]; ++c) w.varint(e.extra_corners[c]);
  }
  if (e.flips.empty() && e.merges.empty() && e.repeats.empty()) return std::move(w.buffer());

  entropy::EncodeIo io;
  Models m;
  if (!e.flips.empty()) {
    std::vector<uint8_t> turned(faces, 0);
    for (uint32_t f : e.flips) turned[f] = 1;
    for (uint32_t f = 0; f < faces; ++f)
      io.bit(m.turned[(f ? 2 * turned[f - 1] : 0) + (f > 1 ? turned[f - 2] : 0)], turned[f]);
  }
  if (!e.merges.empty()) {
    std::vector<uint8_t> is_copy(vertices, 0);
    for (auto [v, to] : e.merges) is_copy[v] = 1;
    for (uint32_t v = 0; v < vertices; ++v) io.bit(m.copy[v ? is_copy[v - 1] : 0], is_copy[v]);
    // A target is coded as its rank among the vertices that are no copy (so always one).
    std::vector<uint32_t> rank(vertices, kNone);
    for (uint32_t v = 0, n = 0; v < vertices; ++v)
      if (!is_copy[v]) rank[v] = n++;
    const uint32_t kept = vertices - uint32_t(e.merges.size());
    for (auto [v, to] : e.merges) io.uniform(kept, rank[to]);
  }
  for (size_t i = 0, prev = 0, last_rotation = 0, last_gap = 1; i < e.repeats.size(); ++i) {
    const RepeatedFace& r = e.repeats[i];
    const size_t gap = r.face - prev;
    if (!io.bit(m.same_gap, gap == last_gap)) entropy::code_gamma(io, m.repeat_gap, uint32_t(gap));
    last_gap = gap;
    io.bit(m.repeat_turned[i ? e.repeats[i - 1].turned : 0], r.turned);
    if (!io.bit(m.same_rotation, r.rotation == last_rotation)) entropy::code_gamma(io, m.rotation, r.rotation);
    prev = r.face, last_rotation = r.rotation;
  }
  std::vector<uint8_t> coded = io.rc.finish();  // to the end of the section
  // At most 64 repeats per coded byte (+ 1), as the decoder bounds them: repeats of one face
  // in one way cost far less; zeros after the range coder's bytes are never read.
  if (e.repeats.size() > 64 * (coded.size() + 1)) coded.resize((e.repeats.size() + 63) / 64, 0);
  w.bytes(coded);
  return std::move(w.buffer());
}

std::optional<Status> apply_edits(std::span<const uint8_t> section, Mesh& mesh, Edits* out) {
  core::ByteReader r(section);
  const auto truncated = [] { return make_error(Error::kTruncated, "repair section truncated"); };
  const auto corrupt = [](const std::string& what) { return make_error(Error::kCorrupt, "repair section: " + what); };
  const size_t faces = mesh.face_count(), vertices = mesh.vertex_count();
  const uint64_t flips = r.varint(), merges = r.varint(), extra = r.varint(), repeats = r.varint();
  if (!r.ok()) return truncated();
  if (flips > faces) return corrupt("more turned faces than faces");
  if (merges && merges >= vertices) return corrupt("more vertex copies than vertices");
  // Every stored face takes at least a byte: the count is checked before any allocation.
  if (extra > r.remaining()) return truncated();
  Edits e;
  const size_t final_vertices = vertices - merges;
  for (uint64_t f = 0; f < extra; ++f) {
    const uint64_t deg = r.varint();
    if (!r.ok() || deg > r.remaining()) return truncated();
    for (uint64_t j = 0; j < deg; ++j) {
      const uint64_t v = r.varint();
      if (!r.ok()) return truncated();
      if (v >= final_vertices) return corrupt("stored face beyond the vertices");
      e.extra_corners.push_back(uint32_t(v));
    }
    e.extra_offsets.push_back(uint32_t(e.extra_corners.size()));
  }
  if (!flips && !merges && !repeats && r.remaining()) return corrupt("bytes after the edits");
  if (e.extra_corners.size() + mesh.face_indices.size() >= kNone / 2) return make_error(Error::kTooLarge, "mesh too large");
  // A repeated face takes at least one coded decision: at most 64 per byte left (as FORMAT.md
  // 14's bound), and each repeats a decoded face, so its corners are bounded too.
  if (repeats > 64 * (r.remaining() + 1) || repeats > uint64_t{faces} * 64) return corrupt("more repeated faces than the section can hold");

  // The range-coded rest: a bit per decoded face, then per vertex, each count checked.
  entropy::DecodeIo io(r.bytes(r.remaining()));
  Models m;
  if (flips) {
    e.flips.reserve(size_t(flips));
    uint8_t before = 0, before2 = 0;
    for (uint32_t f = 0; f < faces; ++f) {
      const bool t = io.bit(m.turned[2 * before + before2], false);
      if (t) {
        if (e.flips.size() == flips) return corrupt("more turned faces than their count");
        e.flips.push_back(f);
      }
      before2 = before, before = t;
    }
    if (e.flips.size() != flips) return corrupt("fewer turned faces than their count");
  }
  std::vector<uint8_t> is_copy;
  if (merges) {
    is_copy.assign(vertices, 0);
    std::vector<uint32_t> copies, kept_vertex;
    copies.reserve(size_t(merges)), kept_vertex.reserve(final_vertices);
    for (uint32_t v = 0; v < vertices; ++v) {
      is_copy[v] = io.bit(m.copy[v ? is_copy[v - 1] : 0], false);
      if (!is_copy[v]) {
        kept_vertex.push_back(v);
      } else if (copies.size() == merges) {
        return corrupt("more vertex copies than their count");
      } else {
        copies.push_back(v);
      }
    }
    if (copies.size() != merges) return corrupt("fewer vertex copies than their count");
    for (uint32_t c : copies) e.merges.push_back({c, kept_vertex[io.uniform(uint32_t(final_vertices), 0)]});
  }
  uint64_t repeated_corners = 0;
  e.repeats.reserve(size_t(repeats));
  for (uint64_t i = 0, prev = 0, last_rotation = 0, last_gap = 1; i < repeats; ++i) {
    RepeatedFace f;
    uint64_t gap = last_gap;
    if (!io.bit(m.same_gap, false)) {
      gap = entropy::code_gamma(io, m.repeat_gap, 0);
      if (io.failed || gap == last_gap) return corrupt("bad repeated face gap");
    }
    last_gap = gap;
    f.face = uint32_t(prev + gap);
    if (prev + gap >= faces) return corrupt("repeated face beyond the decoded faces");
    f.turned = io.bit(m.repeat_turned[i ? e.repeats[i - 1].turned : 0], false);
    f.rotation = uint32_t(last_rotation);
    if (!io.bit(m.same_rotation, false)) {
      f.rotation = entropy::code_gamma(io, m.rotation, 0);
      if (io.failed || f.rotation == last_rotation) return corrupt("bad repeated face rotation");
    }
    const uint32_t d = mesh.face_degree(f.face);
    if (f.rotation >= d) return corrupt("repeated face rotation beyond its corners");
    repeated_corners += d;
    if ((i & 1023) == 0 && io.ran_out()) return truncated();
    e.repeats.push_back(f);
    prev = f.face, last_rotation = f.rotation;
  }
  if (repeated_corners + e.extra_corners.size() + mesh.face_indices.size() >= kNone / 2)
    return make_error(Error::kTooLarge, "mesh too large");
  if (io.ran_out()) return truncated();

  // Turn faces back: first corner kept, the others backwards.
  for (uint32_t f : e.flips) std::reverse(mesh.face_indices.begin() + mesh.face_offsets[f] + 1, mesh.face_indices.begin() + mesh.face_offsets[f + 1]);
  // Merge copies into their targets; the others keep their order.
  if (!e.merges.empty()) {
    std::vector<uint32_t> final_id(vertices, kNone);
    uint32_t n = 0;
    for (size_t v = 0; v < vertices; ++v)
      if (!is_copy[v]) {
        final_id[v] = n++;
        if (n - 1 != v) std::copy_n(mesh.positions.begin() + 3 * v, 3, mesh.positions.begin() + 3 * size_t{n - 1});
      }
    for (auto [v, to] : e.merges) final_id[v] = final_id[to];
    mesh.positions.resize(3 * size_t{n});
    for (uint32_t& x : mesh.face_indices) x = final_id[x];
  }
  if (extra) {
    if (mesh.face_offsets.empty()) mesh.face_offsets.push_back(0);
    const uint32_t base = uint32_t(mesh.face_indices.size());
    mesh.face_indices.insert(mesh.face_indices.end(), e.extra_corners.begin(), e.extra_corners.end());
    for (size_t f = 1; f < e.extra_offsets.size(); ++f) mesh.face_offsets.push_back(base + e.extra_offsets[f]);
  }
  if (!e.repeats.empty()) {
    if (mesh.face_offsets.empty()) mesh.face_offsets.push_back(0);
    mesh.face_indices.reserve(mesh.face_indices.size() + size_t(repeated_corners));
    for (const RepeatedFace& f : e.repeats) {
      const uint32_t begin = mesh.face_offsets[f.face], d = mesh.face_offsets[f.face + 1] - begin;
      for (uint32_t j = 0; j < d; ++j)
        mesh.face_indices.push_back(mesh.face_indices[begin + (f.turned ? (f.rotation + d - j) % d : (f.rotation + j) % d)]);
      mesh.face_offsets.push_back(uint32_t(mesh.face_indices.size()));
    }
  }
  if (out) *out = std::move(e);
  return std::nullopt;
}

}  // namespace quadzip::repair
