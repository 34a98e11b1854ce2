// The golden vectors of ../shared/design/proto/golden.txt (cube, pillow, the thesis's 3x4
// torus, plane, odd tube, genus-2 plate), reproduced exactly: opcodes, handle records, vertex
// order, face order, and the reference's flat integer stream.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "connectivity/edge_table.h"
#include "connectivity/thesis_encoder.h"
#include "connectivity/opcodes.h"
#include "random_meshes.h"

using namespace quadzip;
using namespace quadzip::conn;

namespace {

std::vector<long long> ints(const std::string& s) {
  std::vector<long long> out;
  for (size_t i = 0; i < s.size();) {
    if (isdigit(static_cast<unsigned char>(s[i]))) {
      size_t j = i;
      while (j < s.size() && isdigit(static_cast<unsigned char>(s[j]))) ++j;
      out.push_back(std::stoll(s.substr(i, j - i)));
      i = j;
    } else {
      ++i;
    }
  }
  return out;
}

struct Golden {
  std::map<std::string, std::string> kv;
};

std::map<std::string, Golden> load() {
  std::ifstream in(QZ_DESIGN_DIR "/proto/golden.txt");
  std::map<std::string, Golden> out;
  std::string line, name;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) name = line.substr(3);
    else if (auto eq = line.find('='); eq != std::string::npos && !name.empty())
      out[name].kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return out;
}

Mesh faces_mesh(const Golden& g) {
  gen::Faces faces;
  const std::string& s = g.kv.at("faces");
  for (size_t i = s.find('[', 1); i != std::string::npos; i = s.find('[', i + 1)) {
    auto v = ints(s.substr(i, s.find(']', i) - i));
    faces.emplace_back(v.begin(), v.end());
  }
  return gen::make_mesh(static_cast<uint32_t>(std::stoul(g.kv.at("nv"))), faces);
}

// The reference's serialize(): nv, nq, nh, ncomp, (kind, k)*, nops, ops with HOLE side
// information, nhandles, (face, j, gate face, gate local)*.
std::vector<long long> reference_stream(const ConnectivityCode& c) {
  std::vector<long long> s = {c.vertex_count, c.quad_count, c.hole_count, (long long)c.roots.size()};
  for (auto r : c.roots) s.insert(s.end(), {r.hole ? 1 : 0, r.degree});
  s.push_back((long long)c.ops.size());
  size_t hole = 0, bit = 0;
  for (uint8_t op : c.ops) {
    s.push_back(op);
    if (op != kOpHole) continue;
    const uint32_t k = c.hole_degrees[hole++];
    s.push_back(k);
    for (uint32_t i = 0; i < 2 * k - 3; ++i) s.push_back(c.hole_bits[bit++]);
  }
  s.push_back((long long)c.handles.size());
  for (auto h : c.handles) s.insert(s.end(), {h.face, h.local, h.gate_face, h.gate_local});
  return s;
}

std::string op_names(const ConnectivityCode& c) {
  std::string out;
  size_t hole = 0, bit = 0;
  for (uint8_t op : c.ops) {
    if (!out.empty()) out += ' ';
    if (op != kOpHole) {
      out += "Q" + std::to_string(op);
      continue;
    }
    const uint32_t k = c.hole_degrees[hole++];
    out += "HOLE(" + std::to_string(k) + ", (";
    for (uint32_t i = 0; i + 2 < k; ++i) out += (i ? ", " : "") + std::to_string(c.hole_bits[bit++]);
    out += k == 3 ? ",), (" : "), (";
    for (uint32_t i = 1; i < k; ++i) out += (i > 1 ? ", " : "") + std::to_string(c.hole_bits[bit++]);
    out += "))";
  }
  return out;
}

class GoldenVectors : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenVectors, EncoderReproducesTheReferenceExactly) {
  static const auto all = load();
  ASSERT_TRUE(all.count(GetParam())) << "missing golden vector " << GetParam();
  const Golden& g = all.at(GetParam());
  auto t = build_edge_table(faces_mesh(g));
  ASSERT_TRUE(t.ok()) << t.status().message;
  ConquestOrder order;
  const ConnectivityCode code = encode_thesis_connectivity(t.value(), &order);
  EXPECT_EQ(op_names(code), g.kv.at("ops"));
  std::vector<long long> handles;
  for (auto h : code.handles) handles.insert(handles.end(), {h.face, h.local, h.gate_face, h.gate_local});
  EXPECT_EQ(handles, ints(g.kv.at("handles")));
  EXPECT_EQ(std::vector<long long>(order.vertex_order.begin(), order.vertex_order.end()),
            ints(g.kv.at("vorder")));
  std::vector<long long> forder;
  for (auto [f, r] : order.face_order) forder.insert(forder.end(), {f, r});
  EXPECT_EQ(forder, ints(g.kv.at("forder")));
  EXPECT_EQ(reference_stream(code), ints(g.kv.at("stream")));
}

INSTANTIATE_TEST_SUITE_P(Design, GoldenVectors,
                         ::testing::Values("cube", "pillow", "torus3x4", "plane2x2", "tube3x2",
                                           "genus2plate"));

TEST(GoldenVectorsInCode, CubeAndThesisTorusSequences) {
  // Independent of golden.txt: the cube of Table 4.2 and the thesis's 12-quad torus (4.6.1).
  const gen::Faces cube = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                               {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  auto t = build_edge_table(gen::make_mesh(8, cube));
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(op_names(encode_thesis_connectivity(t.value(), nullptr)), "Q13 Q12 Q12 Q6 Q1");

  gen::Faces torus;
  for (uint32_t i = 0; i < 3; ++i)
    for (uint32_t j = 0; j < 4; ++j)
      torus.push_back({4 * i + j, 4 * ((i + 1) % 3) + j, 4 * ((i + 1) % 3) + (j + 1) % 4,
                       4 * i + (j + 1) % 4});
  auto tt = build_edge_table(gen::make_mesh(12, torus));
  ASSERT_TRUE(tt.ok());
  const ConnectivityCode code = encode_thesis_connectivity(tt.value(), nullptr);
  EXPECT_EQ(op_names(code), "Q13 Q13 Q12 Q13 Q12 Q7 Q4 Q4 Q7 Q4 Q1");
  EXPECT_EQ(code.handles.size(), 2u);  // 2g for genus 1
}

}  // namespace
