#include "metadata/face_tags.h"

#include <string>
#include <string_view>
#include <unordered_map>

#include "core/byte_io.h"
#include "core/status.h"
#include "core/corners.h"
#include "entropy/coder_io.h"

namespace quadzip::meta {

namespace {

using entropy::AdaptiveBit;

// For every decoded face, the first face before it across one of its edges (kNoFace if none):
// the face it was most likely reached from.
constexpr uint32_t kNoFace = 0xffffffffu;
std::vector<uint32_t> earlier_neighbours(std::span<const uint32_t> corner_vertex, std::span<const uint32_t> offsets) {
  const core::Corners cs(corner_vertex, offsets);
  std::vector<uint32_t> out(cs.face_count(), kNoFace);
  for (uint32_t f = 0; f < out.size(); ++f)
    for (uint32_t k = offsets[f]; k < offsets[f + 1]; ++k)
      if (cs.twin[k] != core::kNoTwin && cs.face_of[cs.twin[k]] < f) {
        out[f] = cs.face_of[cs.twin[k]];
        break;
      }
  return out;
}

// Per decoded face: the tag of the earlier neighbour (bit), else the previous face's (bit),
// else uniform over the table.
template <class Io>
bool code_tags(Io& io, std::vector<uint32_t>& tags, uint32_t table, std::span<const uint32_t> neighbour) {
  AdaptiveBit same_as_neighbour[2], same_as_previous[2];
  bool last_hit = true;
  for (size_t f = 0; f < tags.size(); ++f) {
    if constexpr (!Io::kEncoding)
      if ((f & 1023) == 0 && io.rc.overrun() > 8) return false;
    const uint32_t want = Io::kEncoding ? tags[f] : 0;
    const uint32_t a = neighbour[f] == kNoFace ? kNoFace : tags[neighbour[f]];
    const uint32_t b = f > 0 ? tags[f - 1] : kNoFace;
    if (a != kNoFace && io.bit(same_as_neighbour[last_hit], want == a)) {
      tags[f] = a, last_hit = true;
      continue;
    }
    if (b != kNoFace && b != a && io.bit(same_as_previous[last_hit], want == b)) {
      tags[f] = b, last_hit = true;
      continue;
    }
    tags[f] = io.uniform(table, want);
    if (tags[f] >= table) return false;
    last_hit = false;
  }
  return true;
}

void put_string(core::ByteWriter& w, const std::string& s) {
  w.varint(s.size());
  w.bytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size()));
}
bool get_string(core::ByteReader& r, std::string& s) {
  const uint64_t n = r.varint();
  if (!r.ok() || n > r.remaining()) return false;
  const auto b = r.bytes(size_t(n));
  s.assign(reinterpret_cast<const char*>(b.data()), b.size());
  return r.ok();
}

}  // namespace

bool has_metadata(const Mesh& m) { return !m.material_libraries.empty() || !m.face_tag_indices.empty(); }

std::optional<Status> check_metadata(const Mesh& m) {
  if (m.face_tag_indices.empty()) return std::nullopt;
  if (m.face_tag_indices.size() != m.face_count())
    return make_error(Error::kInvalidArgument, "face tags do not cover every face");
  for (size_t f = 0; f < m.face_tag_indices.size(); ++f)
    if (m.face_tag_indices[f] >= m.face_tags.size()) {
      Status s = make_error(Error::kBadIndex, "face " + std::to_string(f + 1) + " uses face tag " +
                                                  std::to_string(uint64_t{m.face_tag_indices[f]} + 1) +
                                                  ", which does not exist");
      s.face = int64_t(f);
      return s;
    }
  return std::nullopt;
}

std::vector<uint8_t> encode_metadata(const Mesh& mesh, std::span<const std::pair<uint32_t, uint32_t>> face_order,
                                     std::span<const uint32_t> corner_vertex, std::span<const uint32_t> face_offsets) {
  core::ByteWriter w;
  w.varint(mesh.material_libraries.size());
  for (const std::string& s : mesh.material_libraries) put_string(w, s);
  const bool tagged = !mesh.face_tag_indices.empty();
  // Tags share their names (one group under several smoothing groups): a pool of distinct
  // strings in order of first use, and each tag as four pool indices.
  std::vector<const std::string*> pool;
  std::unordered_map<std::string_view, uint32_t> pool_id;
  std::vector<uint32_t> fields;
  if (tagged)
    for (const FaceTag& t : mesh.face_tags)
      for (const std::string* s : {&t.object, &t.group, &t.material, &t.smoothing}) {
        auto [it, fresh] = pool_id.try_emplace(*s, uint32_t(pool.size()));
        if (fresh) pool.push_back(s);
        fields.push_back(it->second);
      }
  w.varint(pool.size());
  for (const std::string* s : pool) put_string(w, *s);
  w.varint(tagged ? mesh.face_tags.size() : 0);
  if (!tagged) return std::move(w.buffer());
  for (uint32_t x : fields) w.varint(x);
  std::vector<uint32_t> tags(face_order.size());
  for (size_t i = 0; i < face_order.size(); ++i) tags[i] = mesh.face_tag_indices[face_order[i].first];
  entropy::EncodeIo io;
  code_tags(io, tags, uint32_t(mesh.face_tags.size()), earlier_neighbours(corner_vertex, face_offsets));
  const std::vector<uint8_t> bytes = io.rc.finish();
  w.varint(bytes.size());
  w.bytes(bytes);
  return std::move(w.buffer());
}

std::optional<Status> decode_metadata(std::span<const uint8_t> section, Mesh& mesh) {
  core::ByteReader r(section);
  const auto truncated = [] { return make_error(Error::kTruncated, "metadata section truncated"); };
  // Every string takes at least one byte, so a count beyond the bytes left is forged.
  const uint64_t libraries = r.varint();
  if (!r.ok() || libraries > r.remaining()) return truncated();
  mesh.material_libraries.assign(size_t(libraries), {});
  for (std::string& s : mesh.material_libraries)
    if (!get_string(r, s)) return truncated();
  const uint64_t strings = r.varint();
  if (!r.ok() || strings > r.remaining()) return truncated();
  std::vector<std::string> pool(static_cast<size_t>(strings));
  for (std::string& s : pool)
    if (!get_string(r, s)) return truncated();
  const uint64_t table = r.varint();
  if (!r.ok() || table > r.remaining() / 4) return truncated();
  if (table == 0) {
    if (strings) return make_error(Error::kCorrupt, "metadata strings without face tags");
    if (r.remaining()) return make_error(Error::kCorrupt, "bytes after the metadata");
    return std::nullopt;
  }
  if (mesh.face_count() == 0) return make_error(Error::kCorrupt, "face tags for a mesh without faces");
  mesh.face_tags.assign(size_t(table), {});
  for (FaceTag& t : mesh.face_tags)
    for (std::string* s : {&t.object, &t.group, &t.material, &t.smoothing}) {
      const uint64_t x = r.varint();
      if (!r.ok()) return truncated();
      if (x >= pool.size()) return make_error(Error::kCorrupt, "face tag names a string that does not exist");
      *s = pool[size_t(x)];
    }
  const uint64_t size = r.varint();
  if (!r.ok() || size > r.remaining()) return truncated();
  entropy::DecodeIo io(r.bytes(size_t(size)));
  if (r.remaining()) return make_error(Error::kCorrupt, "bytes after the metadata");
  std::vector<uint32_t> tags(mesh.face_count());
  const std::vector<uint32_t> neighbour = earlier_neighbours(mesh.face_indices, mesh.face_offsets);
  if (!code_tags(io, tags, uint32_t(table), neighbour) || io.failed || io.rc.overrun() > 8)
    return make_error(io.rc.overrun() > 8 ? Error::kTruncated : Error::kCorrupt, "face tags corrupt or truncated");
  mesh.face_tag_indices = std::move(tags);
  return std::nullopt;
}

}  // namespace quadzip::meta
