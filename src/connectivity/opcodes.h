// The 13 quad interaction types of thesis Table 4.1 plus the HOLE record, and the run rule
// that decides which edges of a conquered face become gates. Shared by encoder and decoder:
// every table here must match on both sides exactly.
//
// Local numbering (design/connectivity.md 1.1): a face entered through gate half-edge l0 has
// half-edges l0..l{k-1} in winding order and vertices w_i = start(l_i). For a quad, l1 = n
// (AG.n), l2 = f (AG.f, the facing edge), l3 = p (AG.p). "B" = the face across is conquered.
#pragma once

#include <array>
#include <cstdint>

namespace quadzip::conn {

inline constexpr uint8_t kOpHole = 14;  // opcodes 1..13 are Q1..Q13

// The five bits of a quad case: edges p, f, n on the boundary; vertices w2, w3 visited.
struct QuadCase {
  bool p, f, n, v2, v3;
};

// Thesis Table 4.1, indexed by opcode (entry 0 unused).
inline constexpr std::array<QuadCase, 14> kQuadCases = {{
    {0, 0, 0, 0, 0},  // unused
    {1, 1, 1, 1, 1},  // Q1  end of branch
    {1, 1, 0, 1, 1},  // Q2
    {1, 0, 0, 1, 1},  // Q3  split at w2
    {1, 0, 1, 1, 1},  // Q4
    {1, 0, 0, 0, 1},  // Q5
    {0, 1, 1, 1, 1},  // Q6
    {0, 1, 0, 1, 1},  // Q7  split
    {0, 0, 0, 1, 1},  // Q8  3-way split
    {0, 0, 1, 1, 1},  // Q9  split at w3
    {0, 0, 0, 0, 1},  // Q10 split at w3
    {0, 0, 0, 1, 0},  // Q11 split at w2
    {0, 0, 1, 1, 0},  // Q12
    {0, 0, 0, 0, 0},  // Q13
}};

constexpr uint8_t case_key(bool p, bool f, bool n, bool v2, bool v3) {
  return static_cast<uint8_t>(p << 4 | f << 3 | n << 2 | v2 << 1 | v3);
}

// Opcode of each 5-bit case key; 0 marks the 19 keys a manifold mesh cannot produce.
inline constexpr std::array<uint8_t, 32> kOpOfKey = [] {
  std::array<uint8_t, 32> t{};
  for (uint8_t op = 1; op <= 13; ++op) {
    const QuadCase& c = kQuadCases[op];
    t[case_key(c.p, c.f, c.n, c.v2, c.v3)] = op;
  }
  return t;
}();

// The run rule (design/connectivity.md section 3) for a face of degree k: the first edge of
// every maximal run of non-boundary edges between visited vertices is a gate. vvis[i] says
// whether w_i is visited (vvis[0] = vvis[1] = true), ebnd[i] whether edge l_i is B (i >= 1).
// Calls on_gate(i) for every gate in ascending i. Must match the encoder exactly.
template <class VisitedFn, class BoundaryFn, class GateFn>
constexpr void for_each_run_gate(uint32_t k, VisitedFn vvis, BoundaryFn ebnd, GateFn on_gate) {
  uint32_t i = 1;
  while (i < k) {
    if (ebnd(i)) {
      ++i;
      continue;
    }
    on_gate(i);
    uint32_t j = i + 1;
    while (j < k && !vvis(j)) ++j;
    i = j;
  }
}

// Per quad opcode: bit i set (i = 1..3) if edge l_i is a gate, and if it is a B edge.
struct QuadShape {
  uint8_t gate_mask;
  uint8_t boundary_mask;
  uint8_t new_vertex_mask;  // bit 2: w2 new, bit 3: w3 new
};

inline constexpr std::array<QuadShape, 14> kQuadShapes = [] {
  std::array<QuadShape, 14> t{};
  for (uint8_t op = 1; op <= 13; ++op) {
    const QuadCase& c = kQuadCases[op];
    const bool vis[4] = {true, true, c.v2, c.v3};
    const bool bnd[4] = {false, c.n, c.f, c.p};
    QuadShape s{};
    for_each_run_gate(
        4, [&](uint32_t i) { return vis[i]; }, [&](uint32_t i) { return bnd[i]; },
        [&](uint32_t i) { s.gate_mask |= static_cast<uint8_t>(1u << i); });
    for (int i = 1; i < 4; ++i)
      if (bnd[i]) s.boundary_mask |= static_cast<uint8_t>(1u << i);
    if (!c.v2) s.new_vertex_mask |= 4;
    if (!c.v3) s.new_vertex_mask |= 8;
    t[op] = s;
  }
  return t;
}();

}  // namespace quadzip::conn
