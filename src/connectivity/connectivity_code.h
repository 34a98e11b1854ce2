// The symbols of a coded connectivity, independent of how they are serialised: what the
// conquest writes and what Wrap&Zip reads (design/connectivity.md sections 4 and 10).
#pragma once

#include <cstdint>
#include <vector>

namespace quadzip::conn {

struct ComponentRoot {
  bool hole = false;  // true: the root is a virtual hole face (the component has a border)
  uint32_t degree = 4;
};

// A handle record (design/connectivity.md 5.3): half-edge `local` of the face with decoder
// index `face` is the twin of the pending gate `gate_local` of earlier face `gate_face`.
struct HandleRecord {
  uint32_t face, local, gate_face, gate_local;
  friend bool operator==(const HandleRecord&, const HandleRecord&) = default;
};

struct ConnectivityCode {
  uint32_t vertex_count = 0;
  uint32_t quad_count = 0;
  uint32_t hole_count = 0;
  std::vector<ComponentRoot> roots;
  std::vector<uint8_t> ops;             // 1..13 = Q1..Q13, 14 = HOLE
  // Per HOLE op, in op order: its degree k, then in hole_bits k-2 vertex bits (w2..w{k-1}
  // visited) followed by k-1 edge bits (l1..l{k-1} on the boundary).
  std::vector<uint32_t> hole_degrees;
  std::vector<uint8_t> hole_bits;
  std::vector<HandleRecord> handles;    // in non-decreasing `face` order
};

}  // namespace quadzip::conn
