// Byte layout of the v1 connectivity section (docs/FORMAT.md, "Connectivity section v1"):
// varint counts, 4-bit opcodes, HOLE records with only their unforced bits, handle records.
#pragma once

#include <span>

#include "connectivity/connectivity_code.h"
#include "core/byte_io.h"
#include "quadzip/types.h"

namespace quadzip::conn {

void write_thesis_stream(const ConnectivityCode& code, core::ByteWriter& out);

// Parses a section. Every count is checked against the bytes that must back it before any
// allocation, so memory stays proportional to the section's size.
Result<ConnectivityCode> read_thesis_stream(std::span<const uint8_t> section);

}  // namespace quadzip::conn
