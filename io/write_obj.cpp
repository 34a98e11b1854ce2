// OBJ writer. Coordinates use std::to_chars's shortest round-trip form,
// so every float32 reads back bit for bit.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "quadzip/io/obj.h"

namespace quadzip::io {

void append_obj_vertices(std::span<const float> positions, std::string& out) {
  char buf[32];
  for (size_t i = 0; i + 3 <= positions.size(); i += 3) {
    out += 'v';
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      auto r = std::to_chars(buf, buf + sizeof buf, positions[i + size_t(a)]);
      out.append(buf, r.ptr);
    }
    out += '\n';
  }
}

void append_obj_faces(std::span<const uint32_t> face_offsets, std::span<const uint32_t> corners, std::string& out) {
  char buf[24];
  for (size_t f = 0; f + 1 < face_offsets.size(); ++f) {
    out += 'f';
    for (uint32_t c = face_offsets[f]; c < face_offsets[f + 1]; ++c) {
      out += ' ';
      auto r = std::to_chars(buf, buf + sizeof buf, uint64_t{corners[c]} + 1);
      out.append(buf, r.ptr);
    }
    out += '\n';
  }
}

std::string write_obj(const Mesh& m) {
  std::string out;
  out.reserve(m.vertex_count() * 40 + m.face_indices.size() * 8);
  char buf[64];
  // Metadata text on one line: a line break inside a name (possible from the API or a forged
  // stream) would otherwise start a new OBJ statement, and a final backslash would join the
  // next line to this one (found by fuzz_obj).
  const auto line = [&](const char* key, const std::string& value) {
    out += key;
    if (!value.empty()) out += ' ';
    for (char c : value) out += c == '\n' || c == '\r' ? ' ' : c;
    if (out.back() == '\\') out += ' ';  // a final backslash would continue the line (the reader trims the space)
    out += '\n';
  };
  for (const std::string& lib : m.material_libraries) line("mtllib", lib);
  const bool colored = m.colors.size() == m.positions.size() && !m.colors.empty();
  if (!colored) append_obj_vertices(m.positions, out);
  for (size_t v = 0; colored && v < m.vertex_count(); ++v) {  // v x y z r g b
    out += 'v';
    for (int a = 0; a < 6; ++a) {
      out += ' ';
      auto r = std::to_chars(buf, buf + sizeof buf, a < 3 ? m.positions[3 * v + a] : m.colors[3 * v + a - 3]);
      out.append(buf, r.ptr);
    }
    out += '\n';
  }
  const auto table = [&](const char* key, const std::vector<float>& values, int dim) {
    for (size_t i = 0; i + dim <= values.size(); i += dim) {
      out += key;
      for (int a = 0; a < dim; ++a) {
        out += ' ';
        auto r = std::to_chars(buf, buf + sizeof buf, values[i + a]);
        out.append(buf, r.ptr);
      }
      out += '\n';
    }
  };
  const bool uv = !m.texcoord_indices.empty(), nrm = !m.normal_indices.empty();
  if (uv) table("vt", m.texcoords, 2);
  if (nrm) table("vn", m.normals, 3);
  const auto index = [&](uint32_t i) {
    auto r = std::to_chars(buf, buf + sizeof buf, uint64_t{i} + 1);
    out.append(buf, r.ptr);
  };
  const bool tagged = m.face_tag_indices.size() == m.face_count();
  if (!tagged && !uv && !nrm) {
    append_obj_faces(m.face_offsets, m.face_indices, out);
    return out;
  }
  FaceTag current;  // what a reader has in effect before the first tag line
  for (size_t f = 0; f < m.face_count(); ++f) {
    if (tagged && m.face_tag_indices[f] < m.face_tags.size() && !(m.face_tags[m.face_tag_indices[f]] == current)) {
      const FaceTag& t = m.face_tags[m.face_tag_indices[f]];
      if (t.object != current.object) line("o", t.object);
      if (t.group != current.group) line("g", t.group);
      if (t.material != current.material) line("usemtl", t.material);
      if (t.smoothing != current.smoothing) line("s", t.smoothing.empty() ? std::string("off") : t.smoothing);
      current = t;
    }
    out += 'f';
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      out += ' ';
      index(m.face_indices[c]);
      const bool has_uv = uv && m.texcoord_indices[c] != kNoAttribute;
      const bool has_n = nrm && m.normal_indices[c] != kNoAttribute;
      if (has_uv || has_n) out += '/';
      if (has_uv) index(m.texcoord_indices[c]);
      if (has_n) out += '/', index(m.normal_indices[c]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace quadzip::io
