// Crc32: zlib's CRC-32 of a buffer of any size, the checksum of snapshots and checkpoints.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>

namespace dfc {

// The CRC-32 of (the bytes `crc_so_far` covers) followed by `data`: Crc32Continue(Crc32(a, n), b,
// m) is the Crc32 of a and b laid end to end, for records whose parts are not contiguous in memory
// (the write-ahead log's header and payload, replay/wal.h).
inline std::uint32_t Crc32Continue(std::uint32_t crc_so_far, const void* data,
                                   std::uint64_t bytes) {
  // crc32_z takes size_t lengths; 1 GiB pieces keep within any zlib's internal limits.
  uLong crc = crc_so_far;
  const auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {
    const std::uint64_t n = std::min<std::uint64_t>(bytes, std::uint64_t{1} << 30);
    crc = crc32_z(crc, p, n);
    p += n;
    bytes -= n;
  }
  return static_cast<std::uint32_t>(crc);
}

inline std::uint32_t Crc32(const void* data, std::uint64_t bytes) {
  return Crc32Continue(static_cast<std::uint32_t>(crc32_z(0L, Z_NULL, 0)), data, bytes);
}

}  // namespace dfc
