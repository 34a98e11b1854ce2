// Fuzz target: the OBJ reader. Any text parses or fails with file:line; what parses writes back
// to text that parses to the same positions (bit for bit) and faces.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "obj.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto obj = quadzip::io::parse_obj(text, "fuzz.obj");
  if (!obj.ok()) {
    if (obj.status().message.rfind("fuzz.obj:", 0) != 0) std::abort();
    return 0;
  }
  const quadzip::Mesh& m = obj.value().mesh;
  (void)quadzip::analyze(m);
  auto again = quadzip::io::parse_obj(quadzip::io::write_obj(m), "again.obj");
  if (!again.ok()) std::abort();
  const quadzip::Mesh& n = again.value().mesh;
  if (n.positions.size() != m.positions.size() || n.face_indices != m.face_indices ||
      n.face_offsets != m.face_offsets ||
      (!m.positions.empty() &&
       std::memcmp(n.positions.data(), m.positions.data(), 4 * m.positions.size()) != 0))
    std::abort();
  return 0;
}
