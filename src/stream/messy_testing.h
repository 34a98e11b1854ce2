// For tests only: how encode() codes messy input. kSmaller (the default): manifold pieces plus
// repair edits, or the face list where that is smaller; the others force one of the two.
#pragma once

namespace quadzip::stream {

enum class MessyCoding { kSmaller, kRepair, kFaceList };
void choose_messy_coding_for_testing(MessyCoding coding);

}  // namespace quadzip::stream
