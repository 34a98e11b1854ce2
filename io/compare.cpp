// Round-trip comparison for `quadzip verify` and the tests.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "quadzip/io/compare.h"

namespace quadzip::io {
namespace {

// Faces as oriented cyclic sequences: rotate each to start at its smallest vertex, then sort.
std::vector<std::vector<uint32_t>> canonical(const Mesh& m, const std::vector<uint32_t>* map) {
  std::vector<std::vector<uint32_t>> faces(m.face_count());
  for (size_t f = 0; f < m.face_count(); ++f) {
    auto c = m.face(f);
    std::vector<uint32_t> v(c.begin(), c.end());
    if (map)
      for (uint32_t& x : v) x = (*map)[x];
    std::rotate(v.begin(), std::min_element(v.begin(), v.end()), v.end());
    faces[f] = std::move(v);
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

}  // namespace

std::optional<std::string> compare_roundtrip(const Mesh& a, const Mesh& b, const EncodeReport& r,
                                             double tolerance, double* max_error) {
  if (a.vertex_count() != b.vertex_count())
    return "vertex count " + std::to_string(a.vertex_count()) + " became " +
           std::to_string(b.vertex_count());
  if (a.face_count() != b.face_count())
    return "face count " + std::to_string(a.face_count()) + " became " +
           std::to_string(b.face_count());
  if (r.vertex_order.size() != a.vertex_count() || r.face_order.size() != a.face_count())
    return std::string("encoder report does not cover the mesh");
  double worst = 0;
  for (size_t i = 0; i < b.vertex_count(); ++i) {
    const float* x = &a.positions[3 * size_t{r.vertex_order[i]}];
    const float* y = &b.positions[3 * i];
    if (tolerance == 0) {
      if (std::memcmp(x, y, 12) != 0)
        return "position of vertex " + std::to_string(r.vertex_order[i] + 1) + " changed";
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const double d = std::fabs(double(x[k]) - double(y[k]));
      if (!(d <= tolerance))
        return "vertex " + std::to_string(r.vertex_order[i] + 1) + " moved by " + std::to_string(d) +
               ", more than " + std::to_string(tolerance);
      worst = std::max(worst, d);
    }
  }
  if (max_error) *max_error = worst;
  for (size_t f = 0; f < b.face_count(); ++f) {
    auto [of, rot] = r.face_order[f];
    auto orig = a.face(of);
    auto dec = b.face(f);
    if (orig.size() != dec.size()) return "face " + std::to_string(of + 1) + " changed degree";
    for (size_t i = 0; i < dec.size(); ++i)
      if (r.vertex_order[dec[i]] != orig[(rot + i) % orig.size()])
        return "face " + std::to_string(of + 1) + " changed";
  }
  if (canonical(a, nullptr) != canonical(b, &r.vertex_order))
    return std::string("face sets differ as oriented cyclic sequences");
  // Per-corner attributes: every corner keeps exactly its value (or its absence).
  const struct {
    const std::vector<float>&va, &vb;
    const std::vector<uint32_t>&ia, &ib;
    int dim;
    const char* name;
    double tolerance;  // < 0: exact
    bool unit;         // compare with the input normalised
  } attrs[] = {{a.texcoords, b.texcoords, a.texcoord_indices, b.texcoord_indices, 2, "texture coordinate",
                r.texcoord_bits ? r.texcoord_max_error + 1e-6 : -1, false},
               {a.normals, b.normals, a.normal_indices, b.normal_indices, 3, "normal",
                r.normal_bits ? r.normal_max_error + 1e-6 : -1, true}};
  for (const auto& at : attrs) {
    if (at.ia.empty() != at.ib.empty()) return std::string(at.name) + "s appeared or vanished";
    if (at.ia.empty()) continue;
    if (at.va.size() != at.vb.size() && at.tolerance < 0) return std::string(at.name) + " table size changed";
    for (size_t f = 0; f < b.face_count(); ++f) {
      auto [of, rot] = r.face_order[f];
      const uint32_t deg = a.face_degree(of);
      for (uint32_t i = 0; i < deg; ++i) {
        const uint32_t ea = at.ia[a.face_offsets[of] + (rot + i) % deg], eb = at.ib[b.face_offsets[f] + i];
        bool same = (ea == kNoAttribute) == (eb == kNoAttribute);
        if (same && ea != kNoAttribute) {
          const float* x = &at.va[size_t{ea} * at.dim];
          const float* y = &at.vb[size_t{eb} * at.dim];
          if (at.tolerance < 0) {
            same = std::memcmp(x, y, 4 * at.dim) == 0;
          } else {
            double len = 0;
            for (int k = 0; k < at.dim; ++k) len += double(x[k]) * x[k];
            len = at.unit && len > 0 ? std::sqrt(len) : 1;
            for (int k = 0; k < at.dim; ++k) same = same && std::fabs(double(x[k]) / len - double(y[k])) <= at.tolerance;
          }
        }
        if (!same) return std::string(at.name) + " of a corner of face " + std::to_string(of + 1) + " changed";
      }
    }
  }
  // Vertex colours, bit for bit, or at 8 bits within the report's bound (finite values; the
  // others became a byte value).
  if (a.colors.empty() != b.colors.empty()) return std::string("vertex colours appeared or vanished");
  if (!a.colors.empty()) {
    if (b.colors.size() != b.positions.size()) return std::string("vertex colour count changed");
    for (size_t i = 0; i < b.vertex_count(); ++i) {
      const float* x = &a.colors[3 * size_t{r.vertex_order[i]}];
      const float* y = &b.colors[3 * i];
      bool same = std::memcmp(x, y, 12) == 0;
      if (!same && r.color_bits) {
        same = true;
        for (int k = 0; k < 3; ++k)
          same = same && (!std::isfinite(x[k]) || std::fabs(double(x[k]) - double(y[k])) <= r.color_max_error);
      }
      if (!same) return "colour of vertex " + std::to_string(r.vertex_order[i] + 1) + " changed";
    }
  }
  // OBJ metadata: the same libraries, and every face the same object, group, material and
  // smoothing group.
  if (a.material_libraries != b.material_libraries) return std::string("mtllib lines changed");
  if (a.face_tag_indices.empty() != b.face_tag_indices.empty()) return std::string("face tags appeared or vanished");
  if (!a.face_tag_indices.empty()) {
    if (b.face_tag_indices.size() != b.face_count()) return std::string("face tags do not cover every face");
    for (size_t f = 0; f < b.face_count(); ++f) {
      const uint32_t of = r.face_order[f].first, ta = a.face_tag_indices[of], tb = b.face_tag_indices[f];
      if (tb >= b.face_tags.size() || !(a.face_tags[ta] == b.face_tags[tb]))
        return "object, group, material or smoothing group of face " + std::to_string(of + 1) + " changed";
    }
  }
  return std::nullopt;
}

}  // namespace quadzip::io
