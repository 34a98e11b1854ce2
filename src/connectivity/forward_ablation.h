// For bench/bench_contexts only: the forward connectivity coded with some of the opcode model's
// contexts dropped, to measure what each is worth. context_mask: 1 d(w0), 2 d(w1),
// 4 d(w2)/d(w3), 8 bits so far (15: all, the format); other masks write streams that do not decode.
#pragma once

#include "connectivity/forward_codec.h"

namespace quadzip::conn {

Result<std::vector<uint8_t>> encode_forward_connectivity_with_contexts(const EdgeTable& table, ConquestOrder* order,
                                                                       ForwardCost* cost, uint32_t context_mask);

}  // namespace quadzip::conn
