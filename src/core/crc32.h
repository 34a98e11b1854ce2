// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of the .qz payload.
#pragma once

#include <cstdint>
#include <span>

namespace quadzip::core {

uint32_t crc32(std::span<const uint8_t> data, uint32_t crc = 0);

}  // namespace quadzip::core
