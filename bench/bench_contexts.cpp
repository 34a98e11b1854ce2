// What each context of the format-2 opcode model is worth: the connectivity section's size with
// contexts dropped (an encoder-only measurement; the coded sizes are real range-coder output).
// Usage: bench_contexts MESH.obj... > table.tsv
#include <cstdio>
#include <filesystem>

#include "connectivity/edge_table.h"
#include "connectivity/forward_ablation.h"
#include "quadzip/io.h"

int main(int argc, char** argv) {
  const struct { unsigned mask; const char* name; } variants[] = {
      {0, "no_context"}, {8, "bits_so_far"}, {8 | 1, "+d(w0)"}, {8 | 2, "+d(w1)"},
      {8 | 1 | 2, "+d(w0),d(w1)"}, {15, "+d(w2)/d(w3)=full"}};
  std::printf("mesh");
  for (auto& v : variants) std::printf("\t%s", v.name);
  std::printf("\n");
  for (int a = 1; a < argc; ++a) {
    auto obj = quadzip::io::read_obj(argv[a]);
    if (!obj.ok()) continue;
    auto t = quadzip::conn::build_edge_table(obj.value().mesh);
    if (!t.ok()) continue;
    std::printf("%s", std::filesystem::path(argv[a]).stem().c_str());
    for (auto& v : variants) {
      auto s = quadzip::conn::encode_forward_connectivity_with_contexts(t.value(), nullptr, nullptr, v.mask);
      std::printf("\t%zu", s.ok() ? s.value().size() : 0);
    }
    std::printf("\n");
  }
}
