// For tests only: the order a triangle mesh's positions are coded in. kSmaller (the default):
// the conquest's or the traversal's (geometry/traversal.h), whichever codes smaller; the
// others force one.
#pragma once

namespace quadzip::stream {

enum class PositionOrder { kSmaller, kConquest, kTraversal };
void choose_position_order_for_testing(PositionOrder order);

}  // namespace quadzip::stream
