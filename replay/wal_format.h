// The write-ahead log's on-disk format (replay/wal.h states it): segment names, the record
// header's encoding, and the scanner that walks a segment's bytes record by record, resyncing past
// damage. Shared by the writer (replay/wal.cc: it truncates a torn tail at Open) and recovery
// (replay/wal_recovery.cc), so both read the same records from the same bytes. Internal to the
// log; the replay uses replay/wal.h.
//
// Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/status.h"
#include "replay/wal.h"

namespace dfc::replay::wal_format {

// "00000000000000000042.seg" for first LSN 42; and back (false for any other name, which the log
// leaves alone: temp files, a user's notes).
std::string SegmentName(std::uint64_t first_lsn);
bool ParseSegmentName(const std::string& name, std::uint64_t* first_lsn);

struct SegmentFile {
  std::string name;  // file name
  std::string path;  // dir / name
  std::uint64_t first_lsn = 0;
};
// The segments in `dir`, in LSN order; a missing directory has none. Errors name the directory.
StatusOr<std::vector<SegmentFile>> ListSegments(const std::string& dir);

// Fills the 40-byte header of a record (the CRC over the header's key and LSN and the payload).
void EncodeHeader(const WalKey& key, std::uint64_t lsn, const std::uint8_t* payload,
                  std::size_t bytes, std::uint8_t* header);

struct Record {
  WalKey key;
  std::uint64_t lsn = 0;
  std::uint64_t offset = 0;  // of the header in the segment
  const std::uint8_t* payload = nullptr;
  std::size_t bytes = 0;
};

// What a scan of one segment found. Damage is reported here, never an error.
struct Scan {
  std::int64_t records = 0;    // good records (each handed to the callback)
  std::uint64_t good_end = 0;  // end offset of the last good record (0: none)
  std::uint64_t last_lsn = 0;  // LSN of the last good record in file order (0: none)
  bool torn_tail = false;      // the data ends inside a record (last segment only)
  std::uint64_t torn_offset = 0;
  std::vector<WalLoss> corrupt;  // runs of skipped bytes (segment left empty: the caller names it)
};

// Walks `size` bytes of one segment. A record whose magic, length (above kWalMaxPayloadBytes or
// past the end) or CRC does not check starts a damaged run that ends at the next magic whose
// record checks. In the last segment, bytes after the last good record that are a record cut
// short (magic or its prefix, then a header or payload running past the end, or a CRC that fails
// on a record ending exactly at the end), or all zeros (a file extended but never written), are a
// torn tail instead: one torn record, not damage.
Scan ScanSegment(const std::uint8_t* data, std::uint64_t size, bool last_segment,
                 const std::function<void(const Record&)>& on_record);

// Maps the file at `path` read-only and scans it. Errors only for I/O, naming the path.
StatusOr<Scan> ScanSegmentFile(const std::string& path, bool last_segment,
                               const std::function<void(const Record&)>& on_record);

}  // namespace dfc::replay::wal_format
