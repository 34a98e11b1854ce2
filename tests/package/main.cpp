// The package test's consumer: the public headers, both targets, a round trip through bytes
// and OBJ text. Exit 0 and "consumer: ok" only if all of it works.
#include <cstdio>
#include <cstring>

#include <quadzip/analysis.h>
#include <quadzip/io.h>
#include <quadzip/quadzip.h>

int main() {
  if (std::strcmp(quadzip::version(), QUADZIP_VERSION_STRING) != 0 ||
      quadzip::version_number() != QUADZIP_VERSION_NUMBER) {
    std::printf("consumer: header version %s, library %s\n", QUADZIP_VERSION_STRING, quadzip::version());
    return 1;
  }
  // A cube of six quads.
  quadzip::Mesh cube;
  for (int i = 0; i < 8; ++i)
    for (int a = 0; a < 3; ++a) cube.positions.push_back(float((i >> a) & 1));
  const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) cube.add_face(f);
  if (quadzip::analyze(cube).faces != 6 || !quadzip::analyze(cube).codec_ready)
    return std::printf("consumer: analyze\n"), 1;
  quadzip::EncodeReport report;
  auto bytes = quadzip::encode(cube, {}, &report);
  if (!bytes.ok()) return std::printf("consumer: encode: %s\n", bytes.status().message.c_str()), 1;
  auto back = quadzip::decode(bytes.value());
  if (!back.ok()) return std::printf("consumer: decode: %s\n", back.status().message.c_str()), 1;
  if (auto diff = quadzip::io::compare_roundtrip(cube, back.value(), report))
    return std::printf("consumer: round trip: %s\n", diff->c_str()), 1;
  auto obj = quadzip::io::parse_obj(quadzip::io::write_obj(back.value()), "cube.obj");
  if (!obj.ok() || obj.value().mesh.face_count() != 6) return std::printf("consumer: OBJ text\n"), 1;
  std::printf("consumer: ok (quadzip %s, %zu bytes)\n", quadzip::version(), bytes.value().size());
  return 0;
}
