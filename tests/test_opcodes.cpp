// Table 4.1 and the run rule: the gate columns of design/connectivity.md section 2.
#include <gtest/gtest.h>

#include "connectivity/opcodes.h"

using namespace quadzip::conn;

namespace {
constexpr uint8_t N = 2, F = 4, P = 8;  // gate/boundary mask bits for l1, l2, l3
}

TEST(Opcodes, ExactlyThirteenLegalCasesOfThirtyTwo) {
  int legal = 0;
  for (uint8_t key = 0; key < 32; ++key) {
    const bool p = key & 16, f = key & 8, n = key & 4, v2 = key & 2, v3 = key & 1;
    // An edge touching an unvisited vertex cannot be on the boundary.
    const bool possible = !(!v2 && (n || f)) && !(!v3 && (f || p));
    EXPECT_EQ(kOpOfKey[key] != 0, possible) << int(key);
    legal += kOpOfKey[key] != 0;
  }
  EXPECT_EQ(legal, 13);
}

TEST(Opcodes, GateColumnsMatchTheDesignTable) {
  const uint8_t expected[14] = {0, 0, N, F | N, F, N, P, P | N, P | F | N, P | F, P | N, F | N, F, N};
  for (uint8_t op = 1; op <= 13; ++op) EXPECT_EQ(kQuadShapes[op].gate_mask, expected[op]) << "Q" << int(op);
}

TEST(Opcodes, BoundaryAndNewVertexColumnsMatchTheDesignTable) {
  const uint8_t bnd[14] = {0, P | F | N, P | F, P, P | N, P, F | N, F, 0, N, 0, 0, N, 0};
  const uint8_t fresh[14] = {0, 0, 0, 0, 0, 4, 0, 0, 0, 0, 4, 8, 8, 12};
  for (uint8_t op = 1; op <= 13; ++op) {
    EXPECT_EQ(kQuadShapes[op].boundary_mask, bnd[op]) << "Q" << int(op);
    EXPECT_EQ(kQuadShapes[op].new_vertex_mask, fresh[op]) << "Q" << int(op);
  }
}

TEST(Opcodes, RunRuleOnAHoleFaceTakesTheFirstEdgeOfEveryRun) {
  // k = 7: vertices w2 new, w3 visited, w4 new, w5 new, w6 visited; edge 3 on the boundary? no:
  // edges l1..l6 all free except l6 (w6 -> w0) on the boundary.
  const bool vis[7] = {1, 1, 0, 1, 0, 0, 1};
  const bool bnd[7] = {0, 0, 0, 0, 0, 0, 1};
  std::vector<uint32_t> gates;
  for_each_run_gate(7, [&](uint32_t i) { return vis[i]; }, [&](uint32_t i) { return bnd[i]; },
                    [&](uint32_t i) { gates.push_back(i); });
  // Runs: l1 (w1 -> w2 new -> l2 -> w3): gate 1; l3 (w3 -> w4 new, w5 new, -> w6): gate 3.
  EXPECT_EQ(gates, (std::vector<uint32_t>{1, 3}));
}
