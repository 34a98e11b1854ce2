// For tests only: an Edge Table without the one-fan-per-vertex check, so that a test can code
// streams (pinched surfaces) that the decoder must reject.
#pragma once

#include "connectivity/edge_table.h"

namespace quadzip::conn {

// The build behind build_edge_table(), with the last check optional.
Result<EdgeTable> build_table(const Mesh& mesh, bool check_fans, bool borrow);

inline Result<EdgeTable> build_edge_table_without_fan_check(const Mesh& mesh) { return build_table(mesh, false, false); }

}  // namespace quadzip::conn
