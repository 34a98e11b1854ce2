// OBJ reader. One pass over the bytes with std::from_chars; no iostreams per token, so that
// parsing never dominates the codec.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <tuple>

#include "quadzip/io/obj.h"
#include "quadzip/io/files.h"

namespace quadzip::io {
namespace {

// A line's first word as a message may quote it: at most 32 characters, control bytes escaped.
std::string printable(std::string_view word) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const char ch : word.substr(0, 32)) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) out += std::string("\\x") + kHex[c >> 4] + kHex[c & 15];
    else out += ch;
  }
  return word.size() > 32 ? out + "..." : out;
}

Status at_line(const std::string& name, size_t line, const std::string& msg) {
  return Status{Error::kInvalidArgument, name + ":" + std::to_string(line) + ": " + msg};
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view next_token(std::string_view& s) {
  size_t i = 0;
  while (i < s.size() && is_space(s[i])) ++i;
  size_t j = i;
  while (j < s.size() && !is_space(s[j])) ++j;
  std::string_view t = s.substr(i, j - i);
  s.remove_prefix(j);
  return t;
}

bool parse_float(std::string_view t, float& out) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  return ec == std::errc() && p == t.data() + t.size();
}

bool parse_int(std::string_view t, long long& out) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  return ec == std::errc() && p == t.data() + t.size();
}

}  // namespace

Result<MeshFile> parse_obj(std::string_view text, const std::string& name,
                          const std::function<void(double)>& progress) {
  MeshFile obj;
  Mesh& m = obj.mesh;
  m.face_offsets.push_back(0);
  std::map<std::string, size_t> ignored;
  size_t first_ignored_line = 0;  // for the error of a file with nothing of a mesh in it
  std::string first_ignored;
  std::string joined;  // only used for '\' continuations
  std::vector<long long> raw_corners, raw_uv, raw_normal;  // -1: the corner has none
  size_t w_dropped = 0;
  size_t line_no = 0;
  std::vector<float> colors;
  size_t colored = 0, v_extra = 0;  // vertices with r g b; with some other number of extra values
  FaceTag tag;          // in effect
  bool tagged = false;  // some `o`, `g`, `usemtl` or `s` line was seen
  std::vector<uint32_t> face_tag;
  std::map<std::tuple<std::string, std::string, std::string, std::string>, uint32_t> tag_ids;
  size_t pos = 0, next_report = 0;
  while (pos < text.size()) {
    if (progress && pos >= next_report) progress(double(pos) / double(text.size())), next_report = pos + (4u << 20);
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const size_t first_line = line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty() && line.back() == '\\') {
      joined.assign(line.substr(0, line.size() - 1));
      while (pos < text.size()) {
        end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view more = text.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        if (!more.empty() && more.back() == '\r') more.remove_suffix(1);
        const bool cont = !more.empty() && more.back() == '\\';
        joined += ' ';
        joined.append(more.substr(0, more.size() - cont));
        if (!cont) break;
      }
      line = joined;
    }
    std::string_view rest = line;
    const std::string_view key = next_token(rest);
    if (key.empty() || key[0] == '#') continue;
    if (key == "v") {
      float xyz[3];
      for (float& c : xyz)
        if (!parse_float(next_token(rest), c))
          return at_line(name, first_line, "bad vertex coordinate (expected `v x y z`)");
      m.positions.insert(m.positions.end(), xyz, xyz + 3);
      // `v x y z r g b` (a common extension for vertex colours), or `v x y z w`.
      float rgb[3];
      size_t extra = 0;
      for (std::string_view t = next_token(rest); !t.empty() && extra < 4; t = next_token(rest), ++extra)
        if (extra < 3 && !parse_float(t, rgb[extra]))
          return at_line(name, first_line, "bad vertex colour (expected `v x y z [r g b]`)");
      if (extra == 3) {
        colors.insert(colors.end(), rgb, rgb + 3);
        ++colored;
      } else if (extra) {
        ++v_extra;
      }
    } else if (key == "f" || key == "fo") {
      size_t n = 0;
      for (std::string_view tok = next_token(rest); !tok.empty(); tok = next_token(rest), ++n) {
        // a, a/b, a//c, a/b/c: vertex, texture coordinate, normal (1-based or negative).
        std::string_view parts[3];
        size_t count = 0;
        for (std::string_view t = tok; count < 3;) {
          const size_t slash = t.find('/');
          parts[count++] = t.substr(0, slash);
          if (slash == std::string_view::npos) break;
          t.remove_prefix(slash + 1);
        }
        const long long counts[3] = {static_cast<long long>(m.positions.size() / 3),
                                     static_cast<long long>(m.texcoords.size() / 2),
                                     static_cast<long long>(m.normals.size() / 3)};
        long long idx[3] = {-1, -1, -1};
        for (size_t k = 0; k < count; ++k) {
          if (k > 0 && parts[k].empty()) continue;  // a//c
          if (!parse_int(parts[k], idx[k]) || idx[k] == 0)
            return at_line(name, first_line, "bad face corner `" + std::string(tok) + "`");
          if (idx[k] < 0) {
            idx[k] += counts[k];
            if (idx[k] < 0)
              return at_line(name, first_line, "relative index " + std::string(parts[k]) +
                                                   " points before the first " +
                                                   (k == 0 ? "vertex" : k == 1 ? "texture coordinate" : "normal"));
          } else {
            idx[k] -= 1;
          }
        }
        m.face_indices.push_back(static_cast<uint32_t>(std::min<long long>(idx[0], 0xffffffffLL)));
        raw_corners.push_back(idx[0]);
        raw_uv.push_back(idx[1]);
        raw_normal.push_back(idx[2]);
      }
      if (n < 3) return at_line(name, first_line, "face with fewer than 3 corners");
      m.face_offsets.push_back(static_cast<uint32_t>(m.face_indices.size()));
      // The face's tag: the previous face's unless a tag line came in between.
      if (face_tag.empty() || !(m.face_tags[face_tag.back()] == tag)) {
        auto [it, fresh] = tag_ids.try_emplace(std::make_tuple(tag.object, tag.group, tag.material, tag.smoothing),
                                               uint32_t(m.face_tags.size()));
        if (fresh) m.face_tags.push_back(tag);
        face_tag.push_back(it->second);
      } else {
        face_tag.push_back(face_tag.back());
      }
      obj.face_lines.push_back(static_cast<uint32_t>(first_line));
    } else if (key == "vt") {
      float uv[2] = {0, 0}, w = 0;
      if (!parse_float(next_token(rest), uv[0]))
        return at_line(name, first_line, "bad texture coordinate (expected `vt u [v [w]]`)");
      const std::string_view tv = next_token(rest), tw = next_token(rest);
      if ((!tv.empty() && !parse_float(tv, uv[1])) || (!tw.empty() && !parse_float(tw, w)))
        return at_line(name, first_line, "bad texture coordinate (expected `vt u [v [w]]`)");
      if (w != 0) ++w_dropped;
      m.texcoords.insert(m.texcoords.end(), uv, uv + 2);
      ++obj.texcoords;
    } else if (key == "vn") {
      float n[3];
      for (float& c : n)
        if (!parse_float(next_token(rest), c)) return at_line(name, first_line, "bad normal (expected `vn x y z`)");
      m.normals.insert(m.normals.end(), n, n + 3);
      ++obj.normals;
    } else if (key == "o" || key == "g" || key == "usemtl" || key == "s") {
      // The rest of the line, trimmed: `g` may name several groups.
      std::string_view value = rest;
      while (!value.empty() && is_space(value.front())) value.remove_prefix(1);
      while (!value.empty() && is_space(value.back())) value.remove_suffix(1);
      if (key == "s" && value == "0") value = "off";
      std::string& field = key == "o" ? tag.object : key == "g" ? tag.group : key == "usemtl" ? tag.material : tag.smoothing;
      field.assign(value);
      tagged = true;
    } else if (key == "mtllib") {
      std::string_view value = rest;
      while (!value.empty() && is_space(value.front())) value.remove_prefix(1);
      while (!value.empty() && is_space(value.back())) value.remove_suffix(1);
      m.material_libraries.emplace_back(value);
    } else {
      ++ignored[printable(key)];
      if (!first_ignored_line) first_ignored_line = line_no, first_ignored = printable(key);
    }
  }
  if (m.positions.empty() && m.face_offsets.size() == 1 && first_ignored_line)
    return at_line(name, first_ignored_line,
                   "no `v` or `f` line in the file: not an OBJ mesh (this line starts with `" +
                       first_ignored + "`)");
  const long long nv = static_cast<long long>(m.positions.size() / 3);
  for (size_t f = 0; f + 1 < m.face_offsets.size(); ++f)
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c)
      if (raw_corners[c] >= nv)
        return at_line(name, obj.face_lines[f], "face references vertex " +
                                                    std::to_string(raw_corners[c] + 1) +
                                                    " but the file defines " +
                                                    std::to_string(nv) + " vertices");
  // Per-corner attributes, kept only if some corner uses them.
  const long long nt = static_cast<long long>(m.texcoords.size() / 2), nn = static_cast<long long>(m.normals.size() / 3);
  const auto corners_of = [&](const std::vector<long long>& raw, long long count, std::vector<uint32_t>& out,
                              const char* what) -> std::optional<Status> {
    if (std::none_of(raw.begin(), raw.end(), [](long long i) { return i >= 0; })) return std::nullopt;
    out.resize(raw.size());
    for (size_t f = 0; f + 1 < m.face_offsets.size(); ++f)
      for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
        if (raw[c] >= count)
          return at_line(name, obj.face_lines[f], std::string("face references ") + what + " " +
                                                      std::to_string(raw[c] + 1) + " but the file defines " +
                                                      std::to_string(count));
        out[c] = raw[c] < 0 ? kNoAttribute : static_cast<uint32_t>(raw[c]);
      }
    return std::nullopt;
  };
  if (auto e = corners_of(raw_uv, nt, m.texcoord_indices, "texture coordinate")) return *e;
  if (auto e = corners_of(raw_normal, nn, m.normal_indices, "normal")) return *e;
  if (m.face_offsets.size() == 1) m.face_offsets.clear();
  if (tagged && (face_tag.empty() || !(m.face_tags[face_tag.back()] == tag)))
    obj.warnings.push_back("`o`/`g`/`usemtl`/`s` lines that no face follows are dropped");
  if (tagged && !face_tag.empty()) m.face_tag_indices = std::move(face_tag);
  else m.face_tags.clear();
  if (colored && colored == m.vertex_count()) m.colors = std::move(colors);
  else if (colored) obj.warnings.push_back(std::to_string(colored) + " of " + std::to_string(m.vertex_count()) +
                                           " vertices have a colour (`v x y z r g b`); colours are kept only when every vertex has one, so they are dropped");
  if (v_extra) obj.warnings.push_back(std::to_string(v_extra) + " vertices have extra values that are not a colour (`v x y z w`); they are dropped");
  if (w_dropped)
    obj.warnings.push_back(std::to_string(w_dropped) + " texture coordinates have a third (w) component; it is dropped");
  if ((obj.texcoords && m.texcoord_indices.empty()) || (obj.normals && m.normal_indices.empty()))
    obj.warnings.push_back("texture coordinates or normals that no face uses are dropped");
  if (m.texcoord_indices.empty()) m.texcoords.clear();
  if (m.normal_indices.empty()) m.normals.clear();
  for (auto& [k, n] : ignored)
    obj.warnings.push_back(std::to_string(n) + " `" + k + "` line" + (n > 1 ? "s" : "") +
                           " ignored");
  return obj;
}

Result<MeshFile> read_obj(const std::string& path) {
  auto file = FileBytes::read(path);
  if (!file.ok()) return file.status();
  return parse_obj(file.value().text(), path);
}

}  // namespace quadzip::io
