// PLY reading and writing: ASCII, binary_little_endian and binary_big_endian; vertex x, y, z of
// any scalar type; faces as a list property (vertex_indices or vertex_index) of any degree.
// Other properties and elements are read past and reported once as dropped (never silently).
#include <algorithm>
#include <bit>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstring>
#include <thread>

#include "quadzip/io/ply.h"

namespace quadzip::io {
namespace {

enum class Type { kChar, kUChar, kShort, kUShort, kInt, kUInt, kFloat, kDouble, kBad };

Type type_of(std::string_view s) {
  if (s == "char" || s == "int8") return Type::kChar;
  if (s == "uchar" || s == "uint8") return Type::kUChar;
  if (s == "short" || s == "int16") return Type::kShort;
  if (s == "ushort" || s == "uint16") return Type::kUShort;
  if (s == "int" || s == "int32") return Type::kInt;
  if (s == "uint" || s == "uint32") return Type::kUInt;
  if (s == "float" || s == "float32") return Type::kFloat;
  if (s == "double" || s == "float64") return Type::kDouble;
  return Type::kBad;
}
size_t size_of(Type t) {
  switch (t) {
    case Type::kChar: case Type::kUChar: return 1;
    case Type::kShort: case Type::kUShort: return 2;
    case Type::kInt: case Type::kUInt: case Type::kFloat: return 4;
    case Type::kDouble: return 8;
    default: return 0;
  }
}

struct Property {
  std::string name;
  Type type = Type::kBad, count_type = Type::kBad;  // count_type set: a list
  bool list() const { return count_type != Type::kBad; }
};
struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};

// Reads scalars from the body in the file's encoding; fails past the end.
class Body {
 public:
  Body(std::string_view data, int format) : d_(data), format_(format) {}
  bool read(Type t, double& out) {
    if (format_ == 0) {
      while (pos_ < d_.size() && std::isspace(static_cast<unsigned char>(d_[pos_]))) ++pos_;
      size_t end = pos_;
      while (end < d_.size() && !std::isspace(static_cast<unsigned char>(d_[end]))) ++end;
      if (end == pos_) return false;
      auto [p, ec] = std::from_chars(d_.data() + pos_, d_.data() + end, out);
      if (ec != std::errc() || p != d_.data() + end) return false;
      pos_ = end;
      return true;
    }
    const size_t n = size_of(t);
    if (n == 0 || d_.size() - pos_ < n) return false;
    unsigned char b[8];
    std::memcpy(b, d_.data() + pos_, n);
    pos_ += n;
    if (format_ == 2) std::reverse(b, b + n);  // big endian
    switch (t) {
      case Type::kChar: out = int8_t(b[0]); break;
      case Type::kUChar: out = b[0]; break;
      case Type::kShort: { int16_t v; std::memcpy(&v, b, 2); out = v; break; }
      case Type::kUShort: { uint16_t v; std::memcpy(&v, b, 2); out = v; break; }
      case Type::kInt: { int32_t v; std::memcpy(&v, b, 4); out = v; break; }
      case Type::kUInt: { uint32_t v; std::memcpy(&v, b, 4); out = v; break; }
      case Type::kFloat: { float v; std::memcpy(&v, b, 4); out = v; break; }
      case Type::kDouble: { double v; std::memcpy(&v, b, 8); out = v; break; }
      default: return false;
    }
    return true;
  }
  // Binary little endian on a little-endian machine: rows can be copied as they are.
  bool native_binary() const { return format_ == 1 && std::endian::native == std::endian::little; }
  size_t remaining() const { return d_.size() - pos_; }
  // The next n bytes (n <= remaining()).
  const char* take(size_t n) {
    const char* p = d_.data() + pos_;
    pos_ += n;
    return p;
  }
  // Exact float32 for float properties (no trip through double rounding for text).
  bool read_float(Type t, float& out) {
    if (format_ == 0) {
      while (pos_ < d_.size() && std::isspace(static_cast<unsigned char>(d_[pos_]))) ++pos_;
      size_t end = pos_;
      while (end < d_.size() && !std::isspace(static_cast<unsigned char>(d_[end]))) ++end;
      auto [p, ec] = std::from_chars(d_.data() + pos_, d_.data() + end, out);
      if (end == pos_ || ec != std::errc() || p != d_.data() + end) return false;
      pos_ = end;
      return true;
    }
    double v;
    if (!read(t, v)) return false;
    out = static_cast<float>(v);
    return true;
  }

 private:
  std::string_view d_;
  int format_;  // 0 ascii, 1 little endian, 2 big endian
  size_t pos_ = 0;
};

Status ply_error(const std::string& name, const std::string& msg) {
  return Status{Error::kInvalidArgument, name + ": " + msg};
}

}  // namespace

// Header lines end in LF, CR LF, or CR alone (Rhino's exporter): "ply" and its terminator.
bool looks_like_ply(std::string_view text) { return text.substr(0, 4) == "ply\n" || text.substr(0, 4) == "ply\r"; }

namespace {

// The header: format (0 ascii, 1 little endian, 2 big endian), the elements, where the body starts.
struct Header {
  int format = -1;
  std::vector<Element> elements;
  size_t body_at = 0;
};

Result<Header> read_header(std::string_view text, const std::string& name) {
  size_t pos = 0, line_no = 0;
  // The first line's terminator is every header line's: with CR alone, a binary body's first
  // byte may be an LF, which must not be taken for the end of "end_header".
  const std::string_view eol = text.substr(0, 5) == "ply\r\n" ? "\r\n" : text.substr(0, 4) == "ply\r" ? "\r" : "\n";
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    size_t end = text.find(eol, pos);
    if (end == std::string_view::npos) end = text.size();
    line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = std::min(text.size(), end + eol.size());
    ++line_no;
    return true;
  };
  std::string_view line;
  if (!next_line(line) || line != "ply") return ply_error(name, "not a PLY file");
  Header h;
  int& format = h.format;
  std::vector<Element>& elements = h.elements;
  for (;;) {
    if (!next_line(line)) return ply_error(name, "header does not end (no end_header)");
    auto at = [&](const std::string& msg) { return ply_error(name + ":" + std::to_string(line_no), msg); };
    std::vector<std::string_view> w;
    for (size_t i = 0; i < line.size();) {
      while (i < line.size() && line[i] == ' ') ++i;
      size_t j = i;
      while (j < line.size() && line[j] != ' ') ++j;
      if (j > i) w.push_back(line.substr(i, j - i));
      i = j;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() < 2) return at("bad format line");
      format = w[1] == "ascii" ? 0 : w[1] == "binary_little_endian" ? 1 : w[1] == "binary_big_endian" ? 2 : -2;
      if (format == -2) return at("unknown format `" + std::string(w[1]) + "`");
    } else if (w[0] == "element") {
      if (w.size() != 3) return at("bad element line");
      Element e;
      e.name = std::string(w[1]);
      auto [p, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (ec != std::errc()) return at("bad element count");
      elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (elements.empty()) return at("property before any element");
      Property pr;
      if (w.size() == 5 && w[1] == "list") {
        pr.count_type = type_of(w[2]), pr.type = type_of(w[3]), pr.name = std::string(w[4]);
        if (pr.count_type == Type::kBad || pr.count_type == Type::kFloat || pr.count_type == Type::kDouble)
          return at("unsupported list count type");
      } else if (w.size() == 3) {
        pr.type = type_of(w[1]), pr.name = std::string(w[2]);
      } else {
        return at("bad property line");
      }
      if (pr.type == Type::kBad) return at("unsupported property type");
      elements.back().props.push_back(pr);
    } else {
      return at("unknown header line `" + std::string(w[0]) + "`");
    }
  }
  if (format < 0) return ply_error(name, "no format line in the header");
  h.body_at = std::min(pos, text.size());  // a header may end the file without a newline
  return h;
}

}  // namespace

std::optional<PlainPly> plain_binary_ply(std::string_view text) {
  auto h = read_header(text, "");
  if (!h.ok() || h.value().format != 1 || std::endian::native != std::endian::little) return std::nullopt;
  const std::vector<Element>& e = h.value().elements;
  if (e.size() != 2 || e[0].name != "vertex" || e[1].name != "face" || e[0].props.size() != 3 || e[1].props.size() != 1)
    return std::nullopt;
  const char* xyz[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (e[0].props[k].name != xyz[k] || e[0].props[k].type != Type::kFloat || e[0].props[k].list()) return std::nullopt;
  const Property& list = e[1].props[0];
  if (!list.list() || list.count_type != Type::kUChar || (list.type != Type::kInt && list.type != Type::kUInt) ||
      (list.name != "vertex_indices" && list.name != "vertex_index"))
    return std::nullopt;
  PlainPly p;
  p.vertices = e[0].count, p.faces = e[1].count;
  p.vertex_at = h.value().body_at;
  if (p.vertices > (text.size() - p.vertex_at) / 12) return std::nullopt;
  p.face_at = p.vertex_at + 12 * p.vertices;
  return p;
}

Result<MeshFile> parse_ply(std::string_view text, const std::string& name) {
  auto header = read_header(text, name);
  if (!header.ok()) return header.status();
  const int format = header.value().format;
  const std::vector<Element>& elements = header.value().elements;
  const size_t pos = header.value().body_at;
  MeshFile out;
  Mesh& m = out.mesh;
  Body body(text.substr(std::min(pos, text.size())), format);  // a header may end the file without a newline
  std::vector<float> vertex_uvs;
  std::vector<std::pair<uint32_t, uint32_t>> face_uv;  // first entry, count
  std::vector<std::string> dropped;
  for (const Element& e : elements) {
    const bool vertex = e.name == "vertex", face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, ilist = -1, iuv = -1;
    int attr[5] = {-1, -1, -1, -1, -1};  // u, v, nx, ny, nz
    int rgb[3] = {-1, -1, -1};           // red, green, blue (or diffuse_red, ...)
    for (int i = 0; i < int(e.props.size()); ++i) {
      const Property& p = e.props[i];
      const std::string& n = p.name;
      if (vertex && n == "x" && !p.list()) ix = i;
      else if (vertex && n == "y" && !p.list()) iy = i;
      else if (vertex && n == "z" && !p.list()) iz = i;
      else if (vertex && !p.list() && (n == "u" || n == "s" || n == "texture_u")) attr[0] = i;
      else if (vertex && !p.list() && (n == "v" || n == "t" || n == "texture_v")) attr[1] = i;
      else if (vertex && !p.list() && n == "nx") attr[2] = i;
      else if (vertex && !p.list() && n == "ny") attr[3] = i;
      else if (vertex && !p.list() && n == "nz") attr[4] = i;
      else if (vertex && !p.list() && (n == "red" || n == "diffuse_red" || n == "r")) rgb[0] = i;
      else if (vertex && !p.list() && (n == "green" || n == "diffuse_green" || n == "g")) rgb[1] = i;
      else if (vertex && !p.list() && (n == "blue" || n == "diffuse_blue" || n == "b")) rgb[2] = i;
      else if (face && (n == "vertex_indices" || n == "vertex_index") && p.list()) ilist = i;
      else if (face && n == "texcoord" && p.list()) iuv = i;  // per corner: u, v pairs (MeshLab)
      else dropped.push_back(e.name + "." + n);
    }
    const bool vertex_uv = attr[0] >= 0 && attr[1] >= 0, vertex_normal = attr[2] >= 0 && attr[3] >= 0 && attr[4] >= 0;
    if (vertex && !vertex_uv)
      for (int k : {0, 1}) if (attr[k] >= 0) dropped.push_back("vertex." + e.props[attr[k]].name), attr[k] = -1;
    if (vertex && !vertex_normal)
      for (int k : {2, 3, 4}) if (attr[k] >= 0) dropped.push_back("vertex." + e.props[attr[k]].name), attr[k] = -1;
    const bool vertex_color = rgb[0] >= 0 && rgb[1] >= 0 && rgb[2] >= 0;
    if (vertex && !vertex_color)
      for (int& k : rgb) if (k >= 0) dropped.push_back("vertex." + e.props[k].name), k = -1;
    if (vertex && (ix < 0 || iy < 0 || iz < 0)) return ply_error(name, "vertex element without x, y, z");
    if (face && ilist < 0) return ply_error(name, "face element without vertex_indices");
    if (!vertex && !face && e.count) dropped.push_back(e.name + " (" + std::to_string(e.count) + ")");
    if (vertex) m.positions.reserve(3 * std::min<uint64_t>(e.count, text.size()));
    std::vector<uint32_t> corners;
    std::vector<double> list_values;
    // An element without properties holds no data: its rows are not read (a forged count of
    // billions would otherwise spin without consuming a byte; found by fuzz_obj).
    if (e.props.empty()) continue;
    // The binary layout quadzip writes (as most tools do): vertices of float x, y, z alone, faces
    // of one `list uchar int|uint` property, copied in blocks instead of value by value through
    // doubles (a 1M-quad file: its parse is serial work in front of every thread).
    if (body.native_binary() && vertex && e.props.size() == 3 && ix == 0 && iy == 1 && iz == 2 &&
        std::all_of(e.props.begin(), e.props.end(), [](const Property& p) { return p.type == Type::kFloat; }) &&
        e.count <= body.remaining() / 12) {
      const size_t bytes = 12 * size_t(e.count), at = m.positions.size();
      m.positions.resize(at + 3 * size_t(e.count));
      if (bytes) std::memcpy(m.positions.data() + at, body.take(bytes), bytes);  // no null pointer for 0 rows
      continue;
    }
    if (body.native_binary() && face && e.props.size() == 1 && ilist == 0 && e.props[0].count_type == Type::kUChar &&
        (e.props[0].type == Type::kInt || e.props[0].type == Type::kUInt)) {
      const uint64_t nv = m.vertex_count();
      // Reserved from what the bytes can hold (a forged count allocates nothing more).
      m.face_offsets.reserve(size_t(std::min<uint64_t>(e.count, body.remaining() / 13)) + 1);
      m.face_indices.reserve(size_t(std::min<uint64_t>(4 * e.count, body.remaining() / 4)));
      if (m.face_offsets.empty() && e.count) m.face_offsets.push_back(0);
      for (uint64_t r = 0; r < e.count; ++r) {
        if (body.remaining() < 1) return ply_error(name, e.name + " " + std::to_string(r) + ": bad list length");
        const uint32_t n = uint8_t(*body.take(1));
        if (body.remaining() < 4 * size_t{n})
          return ply_error(name, e.name + " " + std::to_string(r) + ": bad vertex index");
        if (n < 3) return ply_error(name, "face " + std::to_string(r + 1) + " has fewer than 3 corners");
        const char* at = body.take(4 * size_t{n});
        for (uint32_t k = 0; k < n; ++k) {
          uint32_t c;
          std::memcpy(&c, at + 4 * k, 4);
          if (e.props[0].type == Type::kInt && int32_t(c) < 0)
            return ply_error(name, e.name + " " + std::to_string(r) + ": bad vertex index");
          if (c >= nv)
            return ply_error(name, "face " + std::to_string(r + 1) + " references vertex " + std::to_string(uint64_t{c} + 1) +
                                       " but the file defines " + std::to_string(nv));
          m.face_indices.push_back(c);
        }
        m.face_offsets.push_back(uint32_t(m.face_indices.size()));
      }
      continue;
    }
    for (uint64_t r = 0; r < e.count; ++r) {
      float xyz[3] = {0, 0, 0}, extra[5] = {0, 0, 0, 0, 0}, color[3] = {0, 0, 0};
      for (int i = 0; i < int(e.props.size()); ++i) {
        const Property& p = e.props[i];
        double v;
        if (p.list()) {
          if (!body.read(p.count_type, v) || v < 0 || v > 1e6)
            return ply_error(name, e.name + " " + std::to_string(r) + ": bad list length");
          const uint64_t n = uint64_t(v);
          if (i == iuv) {  // 2 floats per corner of this face
            if (n % 2) return ply_error(name, "face " + std::to_string(r + 1) + ": texcoord list of odd length");
            const size_t first = m.texcoords.size();
            for (uint64_t k = 0; k < n; ++k) {
              float f;
              if (!body.read_float(p.type, f)) return ply_error(name, "face " + std::to_string(r + 1) + ": bad texcoord");
              m.texcoords.push_back(f);
            }
            face_uv.emplace_back(uint32_t(first / 2), uint32_t(n / 2));
            continue;
          }
          corners.clear();
          for (uint64_t k = 0; k < n; ++k) {
            if (!body.read(p.type, v) || v < 0 || v >= 4294967295.0)
              return ply_error(name, e.name + " " + std::to_string(r) + ": bad vertex index");
            corners.push_back(uint32_t(v));
          }
          if (i == ilist) {
            if (n < 3) return ply_error(name, "face " + std::to_string(r + 1) + " has fewer than 3 corners");
            for (uint32_t c : corners)
              if (c >= m.vertex_count())
                return ply_error(name, "face " + std::to_string(r + 1) + " references vertex " +
                                           std::to_string(c + 1) + " but the file defines " +
                                           std::to_string(m.vertex_count()));
            m.add_face(corners);
          }
          continue;
        }
        const int a = int(std::find(attr, attr + 5, i) - attr), ci = int(std::find(rgb, rgb + 3, i) - rgb);
        if (ci < 3) {
          if (!body.read_float(p.type, color[ci]))
            return ply_error(name, "vertex " + std::to_string(r + 1) + ": bad " + p.name);
        } else if (i == ix || i == iy || i == iz) {
          if (!body.read_float(p.type, xyz[i == ix ? 0 : i == iy ? 1 : 2]))
            return ply_error(name, "vertex " + std::to_string(r + 1) + ": bad coordinate");
        } else if (a < 5) {
          if (!body.read_float(p.type, extra[a]))
            return ply_error(name, "vertex " + std::to_string(r + 1) + ": bad " + p.name);
        } else if (!body.read(p.type, v)) {
          return ply_error(name, e.name + " " + std::to_string(r + 1) + ": data ends early");
        }
      }
      if (vertex) {
        m.positions.insert(m.positions.end(), xyz, xyz + 3);
        if (vertex_uv) vertex_uvs.insert(vertex_uvs.end(), extra, extra + 2);
        if (vertex_normal) m.normals.insert(m.normals.end(), extra + 2, extra + 5);
        if (vertex_color) m.colors.insert(m.colors.end(), color, color + 3);
      }
    }
  }
  // Per-vertex values become per-corner attributes whose entry is the corner's vertex; a face
  // texcoord list gives each of its corners its own entry.
  if (!face_uv.empty()) {
    if (face_uv.size() != m.face_count()) return ply_error(name, "texcoord lists for only some faces");
    m.texcoord_indices.resize(m.face_indices.size());
    for (size_t f = 0; f < m.face_count(); ++f) {
      if (face_uv[f].second != m.face_degree(f))
        return ply_error(name, "face " + std::to_string(f + 1) + ": texcoord list does not match its corners");
      for (uint32_t k = 0; k < m.face_degree(f); ++k) m.texcoord_indices[m.face_offsets[f] + k] = face_uv[f].first + k;
    }
  } else if (!vertex_uvs.empty()) {
    m.texcoords = std::move(vertex_uvs);
    m.texcoord_indices = m.face_indices;
  }
  if (!m.normals.empty()) m.normal_indices = m.face_indices;
  if (!dropped.empty()) {
    std::string list;
    for (size_t i = 0; i < dropped.size() && i < 8; ++i) list += (i ? ", " : "") + dropped[i];
    if (dropped.size() > 8) list += ", ...";
    out.warnings.push_back("PLY properties not supported yet and dropped: " + list);
  }
  return out;
}

// True if every corner of every vertex has the same entry (and every corner one): the
// attribute can be written as a vertex property.
static bool per_vertex(const Mesh& m, const std::vector<uint32_t>& idx, std::vector<uint32_t>& entry_of) {
  entry_of.assign(m.vertex_count(), kNoAttribute);
  for (size_t c = 0; c < idx.size(); ++c) {
    if (idx[c] == kNoAttribute) return false;
    uint32_t& e = entry_of[m.face_indices[c]];
    if (e != kNoAttribute && e != idx[c]) return false;
    e = idx[c];
  }
  return true;
}

std::string ply_header(uint64_t vertices, uint64_t faces) {
  return "ply\nformat binary_little_endian 1.0\ncomment written by quadzip\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

uint64_t ply_vertex_offset(size_t header_bytes, uint64_t first_vertex) { return header_bytes + 12 * first_vertex; }

uint64_t ply_face_offset(size_t header_bytes, uint64_t vertices, uint64_t first_face, uint64_t first_corner) {
  return header_bytes + 12 * vertices + first_face + 4 * first_corner;
}

namespace {

// A little-endian u32 at p, which moves on: by shifts, which compilers turn into one store.
inline void store32(char*& p, uint32_t u) {
  p[0] = char(uint8_t(u)), p[1] = char(uint8_t(u >> 8)), p[2] = char(uint8_t(u >> 16)), p[3] = char(uint8_t(u >> 24));
  p += 4;
}

}  // namespace

void append_ply_vertices(std::span<const float> positions, std::string& out) {
  const size_t at = out.size();
  out.resize(at + 4 * positions.size());
  char* p = out.data() + at;
  for (float x : positions) store32(p, std::bit_cast<uint32_t>(x));
}

bool append_ply_faces(std::span<const uint32_t> offsets, std::span<const uint32_t> corners, std::string& out) {
  const size_t faces = offsets.empty() ? 0 : offsets.size() - 1;
  for (size_t f = 0; f < faces; ++f)
    if (offsets[f + 1] - offsets[f] > 255) return false;
  const size_t at = out.size();
  out.resize(at + faces + 4 * corners.size());
  char* p = out.data() + at;
  for (size_t f = 0; f < faces; ++f) {
    *p++ = char(uint8_t(offsets[f + 1] - offsets[f]));
    for (uint32_t k = offsets[f]; k < offsets[f + 1]; ++k) store32(p, corners[k]);
  }
  return true;
}

std::string write_ply(const Mesh& m, std::string* dropped, unsigned threads) {
  std::vector<uint32_t> uv_of, n_of;
  const bool uv_vertex = !m.texcoord_indices.empty() && per_vertex(m, m.texcoord_indices, uv_of);
  uint32_t max_degree = 0;
  for (size_t f = 0; f < m.face_count(); ++f) max_degree = std::max(max_degree, m.face_degree(f));
  const bool uv_corner = !m.texcoord_indices.empty() && !uv_vertex && max_degree <= 127 &&
                         std::none_of(m.texcoord_indices.begin(), m.texcoord_indices.end(), [](uint32_t x) { return x == kNoAttribute; });
  const bool n_vertex = !m.normal_indices.empty() && per_vertex(m, m.normal_indices, n_of);
  if (dropped) {
    dropped->clear();
    if (!m.texcoord_indices.empty() && !uv_vertex && !uv_corner)
      *dropped += "texture coordinates (some corners have none, or a face has more than 127 corners)";
    if (!m.normal_indices.empty() && !n_vertex) *dropped += std::string(dropped->empty() ? "" : "; ") + "normals (not one per vertex)";
    if (!m.face_tag_indices.empty() || !m.material_libraries.empty())
      *dropped += std::string(dropped->empty() ? "" : "; ") + "OBJ object/group/material names (write .obj to keep them)";
  }
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by quadzip\nelement vertex " +
                    std::to_string(m.vertex_count()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (uv_vertex) out += "property float u\nproperty float v\n";
  if (n_vertex) out += "property float nx\nproperty float ny\nproperty float nz\n";
  // Colours as bytes when they all are (what scanners write), else as floats.
  const bool colored = !m.colors.empty() && m.colors.size() == m.positions.size();
  const bool color_bytes = colored && std::all_of(m.colors.begin(), m.colors.end(), [](float x) {
    return x >= 0 && x <= 255 && x == std::floor(x);
  });
  if (colored) {
    const char* type = color_bytes ? "uchar" : "float";
    for (const char* c : {"red", "green", "blue"}) out += std::string("property ") + type + " " + c + "\n";
  }
  out += "element face " + std::to_string(m.face_count()) + "\nproperty list uchar int vertex_indices\n";
  if (uv_corner) out += "property list uchar float texcoord\n";
  out += "end_header\n";
  // The body's size is known: written in place (byte appends cost a decompress to PLY a fifth
  // of its time), little-endian by shifts, which compilers turn into plain stores.
  const size_t per_vertex_bytes =
      12 + (uv_vertex ? 8 : 0) + (n_vertex ? 12 : 0) + (colored ? (color_bytes ? 3 : 12) : 0);
  const size_t corners = m.face_indices.size(), faces = m.face_count();
  const size_t header = out.size();
  out.resize(header + m.vertex_count() * per_vertex_bytes + faces + 4 * corners + (uv_corner ? faces + 8 * corners : 0));
  // Vertices and faces in ranges, each range at its own offset (a face's follows from its
  // index and its first corner's), on up to `threads` threads: the bytes are the same.
  const size_t vertex_block = header, face_block = header + m.vertex_count() * per_vertex_bytes;
  const size_t face_fixed = uv_corner ? 2 : 1, corner_bytes = uv_corner ? 12 : 4;
  auto write_range = [&](size_t v0, size_t v1, size_t f0, size_t f1) {
    char* p = out.data() + vertex_block + v0 * per_vertex_bytes;
    auto put32 = [&](uint32_t u) { store32(p, u); };
    auto putf = [&](float x) { store32(p, std::bit_cast<uint32_t>(x)); };
    for (size_t v = v0; v < v1; ++v) {
      for (int a = 0; a < 3; ++a) putf(m.positions[3 * v + a]);
      // A vertex no face uses has no entry: write 0.
      if (uv_vertex) for (int a = 0; a < 2; ++a) putf(uv_of[v] == kNoAttribute ? 0.0f : m.texcoords[2 * size_t{uv_of[v]} + a]);
      if (n_vertex) for (int a = 0; a < 3; ++a) putf(n_of[v] == kNoAttribute ? 0.0f : m.normals[3 * size_t{n_of[v]} + a]);
      if (colored)
        for (int a = 0; a < 3; ++a) {
          if (color_bytes) *p++ = char(uint8_t(m.colors[3 * v + a]));
          else putf(m.colors[3 * v + a]);
        }
    }
    if (f0 < f1) p = out.data() + face_block + f0 * face_fixed + size_t{m.face_offsets[f0]} * corner_bytes;
    for (size_t f = f0; f < f1; ++f) {
      auto c = m.face(f);
      const uint8_t n = static_cast<uint8_t>(c.size());  // writer limit: 255 corners
      *p++ = char(n);
      for (uint32_t v : c) put32(v);
      if (uv_corner) {
        *p++ = char(uint8_t(2 * n));  // writer limit: 127 corners with texcoords
        for (uint32_t k = m.face_offsets[f]; k < m.face_offsets[f + 1]; ++k)
          for (int a = 0; a < 2; ++a) putf(m.texcoords[2 * size_t{m.texcoord_indices[k]} + a]);
      }
    }
  };
  const size_t nv = m.vertex_count();
  const unsigned t_count = threads <= 1 || nv + faces < (1u << 18) ? 1
                           : std::min<unsigned>(threads ? threads : std::max(1u, std::thread::hardware_concurrency()), 16);
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < t_count; ++t)
    pool.emplace_back(write_range, nv * t / t_count, nv * (t + 1) / t_count, faces * t / t_count, faces * (t + 1) / t_count);
  write_range(0, nv / t_count, 0, faces / t_count);
  for (std::thread& t : pool) t.join();
  return out;
}

}  // namespace quadzip::io
