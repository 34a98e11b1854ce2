// Fuzz target: the OBJ and PLY readers (told apart by the first line, as read_mesh does). Any
// input parses or fails with the file named; what parses writes back (as OBJ text, and as
// binary PLY when every face has at most 255 corners) to the same positions, bit for bit, and
// faces.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "quadzip/analysis.h"
#include "quadzip/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const bool ply = quadzip::io::looks_like_ply(text);
  auto obj = ply ? quadzip::io::parse_ply(text, "fuzz.ply") : quadzip::io::parse_obj(text, "fuzz.obj");
  if (!obj.ok()) {
    if (obj.status().message.rfind(ply ? "fuzz.ply" : "fuzz.obj:", 0) != 0) std::abort();
    return 0;
  }
  const quadzip::Mesh& m = obj.value().mesh;
  (void)quadzip::analyze(m);
  // nan_any: OBJ text has no way to spell a NaN's payload, so there any NaN matches any NaN;
  // binary PLY keeps every bit.
  auto same = [&](const quadzip::Mesh& n, bool nan_any) {
    if (n.positions.size() != m.positions.size() || n.face_indices != m.face_indices ||
        n.face_offsets != m.face_offsets)
      return false;
    for (size_t i = 0; i < m.positions.size(); ++i) {
      if (nan_any && std::isnan(m.positions[i]) && std::isnan(n.positions[i])) continue;
      if (std::memcmp(&m.positions[i], &n.positions[i], 4) != 0) return false;
    }
    return true;
  };
  auto again = quadzip::io::parse_obj(quadzip::io::write_obj(m), "again.obj");
  if (!again.ok() || !same(again.value().mesh, true)) std::abort();
  bool small = true;
  for (size_t f = 0; f < m.face_count(); ++f) small &= m.face_degree(f) <= 255;
  if (small) {
    auto back = quadzip::io::parse_ply(quadzip::io::write_ply(m), "again.ply");
    if (!back.ok() || !same(back.value().mesh, false)) std::abort();
  }
  return 0;
}
