// quadzip's Python extension (quadzip._quadzip), over the public C++ API only. The Python
// package (python/quadzip/__init__.py) gives it its documented shape; this file converts
// numpy arrays to a quadzip::Mesh and back, and releases the GIL while the codec runs.
//
// Decoded arrays reach numpy without a copy: each std::vector is moved into a capsule that
// owns it, and the numpy array views its buffer.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quadzip/analysis.h"
#include "quadzip/io.h"
#include "quadzip/quadzip.h"

namespace py = pybind11;
using namespace quadzip;

namespace {

// The library's errors, raised in Python as quadzip.Error (a ValueError) with its message.
struct CodecError {
  std::string message;
};

[[noreturn]] void fail(const Status& s) {
  std::string m = s.message;
  if (!s.hint.empty()) m += "; " + s.hint;
  throw CodecError{m};
}
[[noreturn]] void fail(const std::string& m) { throw CodecError{m}; }

// Runs a library call with the GIL released (other Python threads go on meanwhile) and returns
// its value, or raises its error.
template <class Call>
auto unlocked(Call call) {
  std::optional<decltype(call())> r;
  {
    py::gil_scoped_release released;
    r.emplace(call());
  }
  if (!r->ok()) fail(r->status());
  return std::move(*r).value();
}

// A std::vector handed to numpy without copying: the capsule owns it.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule base(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), base);
}

// A C-contiguous array of T from any array-like, or an error naming the argument.
template <class T>
py::array_t<T, py::array::c_style | py::array::forcecast> as_array(const py::handle& h, const char* what) {
  try {
    return py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(h);
  } catch (const py::error_already_set&) {
    fail(std::string(what) + ": not an array of numbers");
  }
}

// Indices: integers, non-negative unless `none_allowed` (then a negative index, or 0xFFFFFFFF as
// decoded meshes carry it, means "no value").
std::vector<uint32_t> indices(const py::handle& h, const char* what, bool none_allowed = false) {
  auto a = py::array::ensure(h);
  if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    fail(std::string(what) + ": an array of integers is needed");
  auto v = as_array<int64_t>(h, what);
  std::vector<uint32_t> out(size_t(v.size()));
  const int64_t* p = v.data();
  for (size_t i = 0; i < out.size(); ++i) {
    if (none_allowed && (p[i] < 0 || p[i] == int64_t(kNoAttribute))) {  // as decode() gives them back
      out[i] = kNoAttribute;
    } else if (p[i] < 0 || p[i] >= int64_t(kNoAttribute)) {
      fail(std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(p[i]) + " is out of range");
    } else {
      out[i] = uint32_t(p[i]);
    }
  }
  return out;
}

// (N, dim) floats -> a flat float32 vector (float64 input is rounded once to float32).
std::vector<float> table(const py::handle& h, int dim, const char* what) {
  auto a = as_array<float>(h, what);
  if (!(a.ndim() == 2 && a.shape(1) == dim) && !(a.ndim() == 1 && a.size() % dim == 0))
    fail(std::string(what) + ": shape (N, " + std::to_string(dim) + ") is needed");
  return std::vector<float>(a.data(), a.data() + a.size());
}

// faces: a (F, k) integer array, or a pair (face_sizes, corners).
void set_faces(Mesh& m, const py::object& faces) {
  if (py::isinstance<py::tuple>(faces) || py::isinstance<py::list>(faces)) {
    auto pair = faces.cast<py::sequence>();
    if (pair.size() != 2) fail("faces: a (F, k) array or a pair (face_sizes, corners) is needed");
    const std::vector<uint32_t> sizes = indices(pair[0], "face_sizes");
    m.face_indices = indices(pair[1], "corners");
    m.face_offsets.assign(1, 0);
    uint64_t total = 0;
    for (uint32_t s : sizes) {
      total += s;
      if (total > m.face_indices.size()) break;
      m.face_offsets.push_back(uint32_t(total));
    }
    if (total != m.face_indices.size())
      fail("faces: face_sizes add up to " + std::to_string(total) + " corners, corners has " +
           std::to_string(m.face_indices.size()));
    if (sizes.empty()) m.face_offsets.clear();
    return;
  }
  auto a = py::array::ensure(faces);
  if (!a || a.ndim() != 2) fail("faces: a (F, k) integer array or a pair (face_sizes, corners) is needed");
  const size_t nf = size_t(a.shape(0)), k = size_t(a.shape(1));
  m.face_indices = indices(faces, "faces");
  if (nf == 0) return;
  m.face_offsets.resize(nf + 1);
  for (size_t f = 0; f <= nf; ++f) m.face_offsets[f] = uint32_t(f * k);
}

// (values, corner_indices) like OBJ's vt / vn, or None.
void set_attribute(const py::object& pair, int dim, const char* what, std::vector<float>& values,
                   std::vector<uint32_t>& idx, size_t corners) {
  if (pair.is_none()) return;
  if (!(py::isinstance<py::tuple>(pair) || py::isinstance<py::list>(pair)) || py::len(pair) != 2)
    fail(std::string(what) + ": a pair (values, corner_indices) is needed");
  auto seq = pair.cast<py::sequence>();
  values = table(seq[0], dim, what);
  idx = indices(seq[1], (std::string(what) + " corner_indices").c_str(), true);
  if (idx.size() != corners)
    fail(std::string(what) + ": " + std::to_string(idx.size()) + " corner indices for " + std::to_string(corners) +
         " corners");
}

// (table, face_indices): a list of dicts {object, group, material, smoothing} (missing keys:
// empty) and one index into it per face, as OBJ's o/g/usemtl/s lines; or None.
void set_tags(Mesh& m, const py::object& pair) {
  if (pair.is_none()) return;
  if (!(py::isinstance<py::tuple>(pair) || py::isinstance<py::list>(pair)) || py::len(pair) != 2)
    fail("tags: a pair (table of dicts, face_indices) is needed");
  auto seq = pair.cast<py::sequence>();
  if (!py::isinstance<py::sequence>(seq[0]) || py::isinstance<py::str>(seq[0]))
    fail("tags: the table is a list of dicts with keys object, group, material, smoothing");
  for (const py::handle entry : seq[0].cast<py::sequence>()) {
    if (!py::isinstance<py::dict>(entry))
      fail("tags: entry " + std::to_string(m.face_tags.size()) + " is not a dict");
    FaceTag t;
    for (auto [key, value] : entry.cast<py::dict>()) {
      const std::string k = py::str(key);
      if (!py::isinstance<py::str>(value)) fail("tags: entry " + std::to_string(m.face_tags.size()) + "[" + k + "] is not a str");
      std::string* field = k == "object" ? &t.object : k == "group" ? &t.group : k == "material" ? &t.material
                         : k == "smoothing" ? &t.smoothing : nullptr;
      if (!field) fail("tags: entry " + std::to_string(m.face_tags.size()) + " has unknown key '" + k +
                       "' (object, group, material, smoothing)");
      *field = value.cast<std::string>();
    }
    m.face_tags.push_back(std::move(t));
  }
  m.face_tag_indices = indices(seq[1], "tags face_indices");
  if (m.face_tag_indices.size() != m.face_count())
    fail("tags: " + std::to_string(m.face_tag_indices.size()) + " face indices for " + std::to_string(m.face_count()) +
         " faces");
  for (size_t f = 0; f < m.face_tag_indices.size(); ++f)
    if (m.face_tag_indices[f] >= m.face_tags.size())
      fail("tags face_indices[" + std::to_string(f) + "] = " + std::to_string(m.face_tag_indices[f]) +
           " is past the table's " + std::to_string(m.face_tags.size()) + " entries");
}

// What a Mesh carries besides vertices and faces (all optional: None).
struct Extras {
  py::object uv = py::none(), normals = py::none(), colors = py::none(), tags = py::none();
  std::vector<std::string> material_libraries;
};

// The arrays of encode(), write() and a decoded mesh as a quadzip::Mesh.
Mesh mesh_from(const py::handle& vertices, const py::object& faces, const Extras& x) {
  Mesh m;
  m.positions = table(vertices, 3, "vertices");
  set_faces(m, faces);
  set_attribute(x.uv, 2, "uv", m.texcoords, m.texcoord_indices, m.face_indices.size());
  set_attribute(x.normals, 3, "normals", m.normals, m.normal_indices, m.face_indices.size());
  if (!x.colors.is_none()) {
    m.colors = table(x.colors, 3, "colors");
    if (m.colors.size() != m.positions.size())
      fail("colors: " + std::to_string(m.colors.size() / 3) + " colours for " + std::to_string(m.vertex_count()) +
           " vertices");
  }
  set_tags(m, x.tags);
  m.material_libraries = x.material_libraries;
  return m;
}

ResidualCoding residual_coding(const std::string& name) {
  if (name == "auto") return ResidualCoding::kAuto;
  if (name == "adaptive") return ResidualCoding::kAdaptive;
  if (name == "tables") return ResidualCoding::kTables;
  fail("residuals: 'auto', 'adaptive' or 'tables'");
}

py::bytes encode_py(const py::handle& vertices, const py::object& faces, const py::object& uv,
                    const py::object& normals, const py::object& colors, const py::object& tags,
                    std::vector<std::string> material_libraries, std::optional<uint32_t> bits,
                    std::optional<uint32_t> uv_bits, std::optional<uint32_t> normal_bits,
                    std::optional<uint32_t> color_bits, const std::string& residuals, bool strict, uint32_t threads, std::optional<uint32_t> part_faces,
                    const py::object& on_part) {
  const Mesh m = mesh_from(vertices, faces, Extras{uv, normals, colors, tags, std::move(material_libraries)});
  EncodeOptions o;
  o.threads = threads;
  if (part_faces) o.part_faces = *part_faces;
  o.quantization_bits = bits.value_or(0);
  o.texcoord_bits = uv_bits.value_or(0), o.normal_bits = normal_bits.value_or(0);
  o.color_bits = color_bits.value_or(0);
  o.residual_coding = residual_coding(residuals);
  o.repair = !strict;
  // on_part(done, parts) as parts are coded, with the GIL taken for the call; an exception in
  // it is raised again once the encoder returns (it does not stop the coding).
  std::optional<py::error_already_set> raised;
  if (!on_part.is_none())
    o.on_part = [&](uint32_t done, uint32_t parts) {
      py::gil_scoped_acquire held;
      try {
        on_part(done, parts);
      } catch (py::error_already_set& e) {
        if (!raised) raised.emplace(std::move(e));
      }
    };
  const std::vector<uint8_t> b = unlocked([&] { return encode(m, o); });
  if (raised) throw std::move(*raised);
  return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
}

// The decoded mesh's arrays as numpy arrays (no copies), in a dict the package wraps.
py::dict mesh_to_dict(Mesh&& m) {
  py::dict d;
  const size_t nv = m.vertex_count(), nf = m.face_count();
  std::vector<uint32_t> sizes(nf);
  for (size_t f = 0; f < nf; ++f) sizes[f] = m.face_degree(f);
  const size_t nc = m.face_indices.size(), nt = m.texcoords.size() / 2, nn = m.normals.size() / 3;
  d["vertices"] = to_numpy(std::move(m.positions), {py::ssize_t(nv), 3});
  d["face_sizes"] = to_numpy(std::move(sizes), {py::ssize_t(nf)});
  d["corners"] = to_numpy(std::move(m.face_indices), {py::ssize_t(nc)});
  if (!m.texcoord_indices.empty())
    d["uv"] = py::make_tuple(to_numpy(std::move(m.texcoords), {py::ssize_t(nt), 2}),
                             to_numpy(std::move(m.texcoord_indices), {py::ssize_t(nc)}));
  if (!m.normal_indices.empty())
    d["normals"] = py::make_tuple(to_numpy(std::move(m.normals), {py::ssize_t(nn), 3}),
                                  to_numpy(std::move(m.normal_indices), {py::ssize_t(nc)}));
  if (!m.colors.empty()) d["colors"] = to_numpy(std::move(m.colors), {py::ssize_t(nv), 3});
  if (!m.face_tag_indices.empty()) {
    py::list tags;
    for (const FaceTag& t : m.face_tags)
      tags.append(py::dict(py::arg("object") = t.object, py::arg("group") = t.group, py::arg("material") = t.material,
                           py::arg("smoothing") = t.smoothing));
    d["tags"] = py::make_tuple(tags, to_numpy(std::move(m.face_tag_indices), {py::ssize_t(nf)}));
  }
  d["material_libraries"] = m.material_libraries;
  return d;
}

std::span<const uint8_t> byte_view(const py::buffer_info& info) {
  return {static_cast<const uint8_t*>(info.ptr), size_t(info.size * info.itemsize)};
}

py::dict decode_py(const py::buffer& data, uint32_t threads) {
  const py::buffer_info info = data.request();
  DecodeOptions o;
  o.threads = threads;
  return mesh_to_dict(unlocked([&] { return decode(byte_view(info), o); }));
}

// Hands each decoded part to a Python callable as a dict of numpy arrays (positions (n, 3),
// face_sizes, corners as global vertex ids) and its place (index, count, first_vertex,
// first_face), in order. The codec runs without the GIL; each call takes it (from whichever
// thread has the next part). An exception in the callable stops the decoding and is raised
// again here.
struct PythonPartSink : PartSink {
  py::object on_part;
  std::optional<py::error_already_set> raised;
  bool begin(const StreamTotals&) override { return true; }
  bool part(const DecodedPart& d) override {
    py::gil_scoped_acquire held;
    try {
      std::vector<float> positions(d.positions.begin(), d.positions.end());
      std::vector<uint32_t> sizes(d.face_offsets.empty() ? 0 : d.face_offsets.size() - 1);
      for (size_t f = 0; f < sizes.size(); ++f) sizes[f] = d.face_offsets[f + 1] - d.face_offsets[f];
      std::vector<uint32_t> corners(d.corners.begin(), d.corners.end());
      py::dict part;
      part["index"] = d.index, part["count"] = d.count;
      part["first_vertex"] = d.first_vertex, part["first_face"] = d.first_face;
      const auto vertices = py::ssize_t(positions.size() / 3);
      part["positions"] = to_numpy(std::move(positions), {vertices, 3});
      const auto faces = py::ssize_t(sizes.size()), count = py::ssize_t(corners.size());
      part["face_sizes"] = to_numpy(std::move(sizes), {faces});
      part["corners"] = to_numpy(std::move(corners), {count});
      on_part(part);
      return true;
    } catch (py::error_already_set& e) {
      raised.emplace(std::move(e));
      return false;
    }
  }
};

void decode_parts_py(const py::buffer& data, py::object on_part, uint32_t threads) {
  const py::buffer_info info = data.request();
  PythonPartSink sink;
  sink.on_part = std::move(on_part);
  DecodeOptions o;
  o.threads = threads;
  std::optional<Status> s;
  {
    py::gil_scoped_release released;
    s = decode_parts(byte_view(info), sink, o);
  }
  if (sink.raised) throw std::move(*sink.raised);
  if (s) fail(*s);
}

// StreamDecoder: decode_parts() fed in pieces; on_part as decode_parts_py's, the GIL released
// while a piece decodes.
struct StreamDecoderPy {
  PythonPartSink sink;
  std::unique_ptr<StreamDecoder> decoder;
  StreamDecoderPy(py::object on_part, uint32_t threads) {
    sink.on_part = std::move(on_part);
    DecodeOptions o;
    o.threads = threads;
    decoder = std::make_unique<StreamDecoder>(sink, o);
  }
  template <class F>
  void run(F&& f) {
    std::optional<Status> s;
    {
      py::gil_scoped_release released;
      s = f();
    }
    if (sink.raised) {
      py::error_already_set e = std::move(*sink.raised);
      sink.raised.reset();
      throw e;
    }
    if (s) fail(*s);
  }
  void feed(const py::buffer& data) {
    const py::buffer_info info = data.request();
    run([&] { return decoder->feed(byte_view(info)); });
  }
  void finish() {
    run([&] { return decoder->finish(); });
  }
};

// PartEncoder: the positions kept here (the encoder reads them until finish()), each part's
// faces converted as encode()'s are, the GIL released while parts code.
struct PartEncoderPy {
  std::vector<float> positions;
  std::unique_ptr<PartEncoder> encoder;
  PartEncoderPy(const py::handle& vertices, std::optional<uint32_t> bits, const std::string& residuals, uint32_t threads) {
    positions = table(vertices, 3, "vertices");
    EncodeOptions o;
    o.threads = threads;
    o.quantization_bits = bits.value_or(0);
    o.residual_coding = residual_coding(residuals);
    encoder = std::make_unique<PartEncoder>(positions, o);
  }
  void add(const py::object& faces) {
    Mesh part;
    set_faces(part, faces);
    std::optional<Status> s;
    {
      py::gil_scoped_release released;
      s = encoder->add(part.face_offsets, part.face_indices);
    }
    if (s) fail(*s);
  }
  py::bytes finish() {
    const std::vector<uint8_t> b = unlocked([&] { return encoder->finish(); });
    return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
  }
};

// The stream's facts as `quadzip info --json` gives them (without "file").
std::string inspect_json_py(const py::buffer& data) {
  const py::buffer_info info = data.request();
  return io::stream_info_json(unlocked([&] { return inspect(byte_view(info)); }));
}

// OBJ or PLY text (told apart by its first line) -> the same dict as decode(), in file order.
py::dict parse_mesh_py(const py::buffer& data, const std::string& name) {
  const py::buffer_info info = data.request();
  const auto bytes = byte_view(info);
  io::MeshFile f = unlocked([&] {
    return io::parse_mesh(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), name);
  });
  py::dict d = mesh_to_dict(std::move(f.mesh));
  d["warnings"] = f.warnings;
  return d;
}

// (text, what PLY could not hold: "" if nothing).
py::tuple write_text_py(const std::string& kind, const py::handle& vertices, const py::object& faces,
                        const py::object& uv, const py::object& normals, const py::object& colors,
                        const py::object& tags, std::vector<std::string> material_libraries) {
  const Mesh m = mesh_from(vertices, faces, Extras{uv, normals, colors, tags, std::move(material_libraries)});
  std::string text, dropped;
  if (kind == "obj") {
    text = io::write_obj(m);
  } else if (kind == "ply") {
    for (size_t f = 0; f < m.face_count(); ++f)
      if (m.face_degree(f) > 255) fail("PLY: face " + std::to_string(f) + " has more than 255 corners; write OBJ");
    text = io::write_ply(m, &dropped);
  } else {
    fail("unknown text format " + kind);
  }
  return py::make_tuple(py::bytes(text), dropped);
}

void write_file_py(const std::string& path, const py::bytes& bytes) {
  const std::string_view view(bytes);
  if (auto s = io::write_file_atomic(path, view, /*force=*/true)) fail(*s);
}

}  // namespace

PYBIND11_MODULE(_quadzip, m) {
  m.doc() = "quadzip's C++ extension; use the quadzip package.";
  static py::exception<CodecError> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const CodecError& e) {
      error(e.message.c_str());
    }
  });
  m.attr("__version__") = version();
  m.attr("format_version") = std::to_string(kFormatMajor) + "." + std::to_string(kFormatMinor);
  m.def("encode", &encode_py, py::arg("vertices"), py::arg("faces"), py::kw_only(), py::arg("uv") = py::none(),
        py::arg("normals") = py::none(), py::arg("colors") = py::none(), py::arg("tags") = py::none(),
        py::arg("material_libraries") = std::vector<std::string>{}, py::arg("bits") = py::none(), py::arg("uv_bits") = py::none(),
        py::arg("normal_bits") = py::none(), py::arg("color_bits") = py::none(), py::arg("residuals") = "auto",
        py::arg("strict") = false,
        py::arg("threads") = 1, py::arg("part_faces") = py::none(), py::arg("on_part") = py::none());
  m.def("decode", &decode_py, py::arg("data"), py::arg("threads") = 1);
  m.def("decode_parts", &decode_parts_py, py::arg("data"), py::arg("on_part"), py::arg("threads") = 1);
  py::class_<StreamDecoderPy>(m, "StreamDecoder")
      .def(py::init<py::object, uint32_t>(), py::arg("on_part"), py::arg("threads") = 1)
      .def("feed", &StreamDecoderPy::feed, py::arg("data"))
      .def("finish", &StreamDecoderPy::finish)
      .def_property_readonly("parts_done", [](const StreamDecoderPy& d) { return d.decoder->parts_done(); })
      .def_property_readonly("part_count", [](const StreamDecoderPy& d) { return d.decoder->part_count(); });
  py::class_<PartEncoderPy>(m, "PartEncoder")
      .def(py::init<py::handle, std::optional<uint32_t>, std::string, uint32_t>(), py::arg("vertices"), py::kw_only(),
           py::arg("bits") = py::none(), py::arg("residuals") = "auto", py::arg("threads") = 1)
      .def("add", &PartEncoderPy::add, py::arg("faces"))
      .def("finish", &PartEncoderPy::finish);
  m.def("inspect_json", &inspect_json_py, py::arg("data"));
  m.def("parse_mesh", &parse_mesh_py, py::arg("data"), py::arg("name"));
  m.def("write_text", &write_text_py, py::arg("kind"), py::arg("vertices"), py::arg("faces"), py::arg("uv"),
        py::arg("normals"), py::arg("colors"), py::arg("tags"), py::arg("material_libraries"));
  m.def("write_file", &write_file_py, py::arg("path"), py::arg("data"));
}
