// Wrap&Zip decoder (thesis 4.4-4.5, Algorithms 3 and 5; design/connectivity.md section 5).
#pragma once

#include <cstdint>
#include <vector>

#include "connectivity/connectivity_code.h"
#include "quadzip/types.h"

namespace quadzip::conn {

// Rebuilds the quads of `code` in conquest order: 4 vertex ids per quad, each quad starting
// at its gate corner; vertex ids are in emission order (isolated vertices last). Linear time,
// no recursion, allocation bounded by the sizes of `code`'s arrays. Every inconsistency of a
// forged code is an Error::kCorrupt, never undefined behaviour. The result is not yet checked
// for being a 2-manifold; the caller does that (decode() runs build_edge_table on it).
Result<std::vector<uint32_t>> decode_wrap_and_zip(const ConnectivityCode& code);

}  // namespace quadzip::conn
