// Crc32: zlib's CRC-32 of a buffer of any size, the checksum of snapshots and checkpoints.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>

namespace dfc {

inline std::uint32_t Crc32(const void* data, std::uint64_t bytes) {
  // crc32_z takes size_t lengths; 1 GiB pieces keep within any zlib's internal limits.
  uLong crc = crc32_z(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {
    const std::uint64_t n = std::min<std::uint64_t>(bytes, std::uint64_t{1} << 30);
    crc = crc32_z(crc, p, n);
    p += n;
    bytes -= n;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace dfc
