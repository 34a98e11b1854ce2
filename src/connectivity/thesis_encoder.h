// Quad-by-quad conquest (thesis 4.3, Algorithms 2 and 4; design/connectivity.md section 4).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "connectivity/connectivity_code.h"
#include "connectivity/edge_table.h"

namespace quadzip::conn {

struct ConquestOrder {
  std::vector<uint32_t> vertex_order;                  // decoded vertex i = input vertex [i]
  std::vector<std::pair<uint32_t, uint32_t>> face_order;  // (input quad, corner of its gate)
};

// Linear time. Never fails on a table that build_edge_table accepted.
ConnectivityCode encode_thesis_connectivity(const EdgeTable& table, ConquestOrder* order);

}  // namespace quadzip::conn
