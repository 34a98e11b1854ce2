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
  const bool side = r.kind != FaceKind::kQuad;
  const uint8_t* vis = side ? hole_vis.data() : r.vis;
  const uint8_t* bnd = side ? hole_bnd.data() : r.bnd;
  const size_t first = stack.size();
  for_each_run_gate(
      r.k, [&](uint32_t i) { return vis[i] != 0; }, [&](uint32_t i) { return bnd[i] != 0; },
      [&](uint32_t i) { stack.push_back(r.base + i); });
  std::reverse(stack.begin() + static_cast<ptrdiff_t>(first), stack.end());
}

}  // namespace quadzip::conn
