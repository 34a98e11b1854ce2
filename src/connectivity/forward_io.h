// Helpers of the forward coder drivers.
#pragma once

#include <algorithm>

#include "connectivity/forward_face.h"
#include "entropy/coder_io.h"

namespace quadzip::conn {

using entropy::DecodeIo;
using entropy::EncodeIo;

// Gates of a coded face by the run rule, pushed in descending local index (nearest pops first).
inline void push_run_gates(std::vector<uint32_t>& stack, const FaceResult& r,
                           const std::vector<uint8_t>& hole_vis, const std::vector<uint8_t>& hole_bnd) {
  const uint8_t* vis = r.own_bits ? r.vis : hole_vis.data();
  const uint8_t* bnd = r.own_bits ? r.bnd : hole_bnd.data();
  const size_t first = stack.size();
  for_each_run_gate(
      r.k, [&](uint32_t i) { return vis[i] != 0; }, [&](uint32_t i) { return bnd[i] != 0; },
      [&](uint32_t i) { stack.push_back(r.base + i); });
  std::reverse(stack.begin() + static_cast<ptrdiff_t>(first), stack.end());
}

}  // namespace quadzip::conn
