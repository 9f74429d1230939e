// The replay's write-ahead log (docs/architecture.md, "Nothing lost on kill -9"): every online
// batch the replay accepts is appended here before its rows become sampleable, and fsynced in
// groups, so that a replay killed at any moment and restarted (snapshot, then this log) still
// holds every batch it acknowledged as durable.
//
// On disk: a directory (RUN/replay.wal) of segment files named by their first LSN, 20 digits
// zero-padded ("00000000000000000001.seg"), so names sort in log order; other files there are left
// alone. A segment is a run of records:
//
//   offset  size  field
//   0       4     magic "DFCW"
//   4       4     uint32 payload length P
//   8       4     uint32 CRC-32 (common/crc32.h) of bytes 12 .. 40 + P (key, LSN and payload)
//   12      4     uint32 actor_id
//   16      4     uint32 incarnation
//   20      8     uint64 seq          (the actor's per-(actor, incarnation) sequence number)
//   28      8     uint64 lsn          (log sequence number: 1, 2, 3, ... over the whole log)
//   36      4     uint32 reserved (0)
//   40      P     payload (replay/wal_codec.h: a TransitionBatch's dims and columns)
//
// Little-endian. P is at most kWalMaxPayloadBytes: a larger length field is damage, never an
// allocation. A record whose magic, length or CRC does not check is skipped: recovery resyncs
// at the next magic whose record checks, and reports the bytes it skipped with their offsets. A
// record cut short at the end of the last segment (a write torn by the kill) is a torn tail:
// dropped, counted, and truncated away when the writer reopens the log.
//
// Group fsync: Append writes into the page cache (one writev(2) of header and payload per record,
// no copy of the payload); the log is fdatasynced when sync_every_ms have passed since the oldest
// unsynced record, or sync_every_records records are unsynced, whichever comes first. durable_lsn()
// is the highest LSN covered by a completed fsync (and, for a new segment, of its directory entry):
// what the replay acknowledges (transport::ReplayAck).
//
// The fdatasync runs on a thread of the writer's own (WalOptions::sync_thread, the default): a
// due group is handed to it and Append returns at once, so the replay's thread never waits on the
// disk; groups that come due while a sync runs are covered by the next one. Measured with
// `dfc bench replay` and `dfc bench dds` (docs/performance.md, "The replay's write-ahead log"):
// inline, every fdatasync stalls the replay's ingest for its whole duration. Segment changes
// (a full segment, Rotate) wait for the last sync of the old segment.
//
// Segments: a new one starts when the current one passes segment_bytes, and at Rotate() (the
// replay calls it as it takes a snapshot). DropThrough(lsn) deletes the segments all of whose
// records are at or below `lsn` (the snapshot covers them).
//
// Thread-safety: a WalWriter is used by one thread (the replay's); durable_lsn(), syncs() and
// sync_seconds() may be read from any thread. Recovery (RecoverWal) runs before a writer opens the
// same directory, and only one writer opens a directory at a time.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::replay {

inline constexpr char kWalMagic[5] = "DFCW";
inline constexpr std::size_t kWalHeaderBytes = 40;

struct WalKey {
  std::uint32_t actor_id = 0;
  std::uint32_t incarnation = 0;
  std::uint64_t seq = 0;
};

struct WalOptions {
  std::string dir;              // created if missing
  double sync_every_ms = 20;    // group-fsync deadline for the oldest unsynced record
  int sync_every_records = 64;  // ... or this many unsynced records (<= 0: no count rule)
  std::int64_t segment_bytes = 64 << 20;
  bool sync_thread = true;  // false: fdatasync on the appending thread (for measurements)
};

// The largest payload a record may hold (and recovery believes a length field of).
inline constexpr std::size_t kWalMaxPayloadBytes = std::size_t{64} << 20;

// What recovery found (reported by the replay on stderr and in its status).
struct WalLoss {
  std::string segment;       // file name
  std::uint64_t offset = 0;  // where the skipped bytes start
  std::uint64_t bytes = 0;   // how many were skipped
};
struct WalRecoveryReport {
  std::int64_t records = 0;          // good records handed to the callback
  std::int64_t skipped_covered = 0;  // good records at or below the snapshot's LSN
  std::uint64_t last_lsn = 0;        // highest good LSN seen (0: none)
  std::int64_t torn_tail = 0;        // 0 or 1: the last segment ended inside a record
  std::uint64_t torn_tail_offset = 0;
  std::vector<WalLoss> corrupt;  // mid-file damage, one entry per skipped run of bytes
  std::string Describe() const;  // one line for the log
};

// Reads every segment in `dir` in LSN order and calls `apply` for each good record whose LSN is
// above `after_lsn` (the snapshot's). A missing directory is an empty log. Errors only for I/O
// (a segment that cannot be read); damage is reported, never an error, never a crash.
StatusOr<WalRecoveryReport> RecoverWal(
    const std::string& dir, std::uint64_t after_lsn,
    const std::function<void(const WalKey& key, std::uint64_t lsn, const std::uint8_t* payload,
                             std::size_t bytes)>& apply);

class WalWriter {
 public:
  // Opens `options.dir` for appending after recovery: truncates a torn tail, and continues the
  // LSNs after `next_lsn - 1` (the recovery's last_lsn + 1, or the snapshot's + 1) in a new
  // segment.
  static StatusOr<std::unique_ptr<WalWriter>> Open(WalOptions options, std::uint64_t next_lsn);
  ~WalWriter();

  // Appends one record; returns its LSN. Syncs when a group is due (see above).
  StatusOr<std::uint64_t> Append(const WalKey& key, const std::uint8_t* payload, std::size_t bytes);
  // Syncs now if anything is unsynced and the group deadline has passed (call it from the
  // replay's poll loop even when nothing arrives, so the last records do not wait for company).
  Status MaybeSync(std::chrono::steady_clock::time_point now);
  Status Sync();  // unconditionally, if anything is unsynced

  std::uint64_t durable_lsn() const;
  std::uint64_t last_lsn() const;
  // Bytes in the live segments, and how long the oldest unsynced record has waited (0: none).
  std::int64_t bytes() const;
  double lag_ms(std::chrono::steady_clock::time_point now) const;
  std::int64_t syncs() const;   // completed fdatasyncs
  double sync_seconds() const;  // wall time spent in them, all together

  // Starts a new segment (the next Append goes there).
  Status Rotate();
  // Deletes every segment whose records all have LSN <= lsn (never the one being written).
  Status DropThrough(std::uint64_t lsn);

 private:
  struct Impl;
  explicit WalWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dfc::replay
