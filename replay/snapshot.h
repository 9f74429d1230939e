// Snapshots: a replay table (or a dataset) on disk, written atomically and read back exactly.
//
// File layout (little-endian):
//   bytes 0-7    magic "DFCSNAP1"
//   bytes 8-15   uint64 length H of the header
//   bytes 16..   SnapshotHeader (replay/snapshot.proto): schema (dims), sizes, ring bookkeeping,
//                rate-limiter counters, the replay's sequence state and write-ahead-log LSN
//                (replay/sequence_streams.h), and per column its name, width, byte offset,
//                size, CRC32
//   then         each column's rows x width float32 values, raw, at 64-byte aligned offsets
// Why raw columns behind a Protobuf header: the header is self-describing and extensible, while the
// bulk moves with a few large write/read calls straight from and into the table's own buffers (no
// per-row encoding), so throughput is bounded by the page cache and the CRC.
//
// Writes are atomic (common/atomic_file.h: a temp file beside PATH, fsynced, renamed over PATH, the
// directory fsynced): a crash leaves the old snapshot or the new one, never a torn file. Reads
// check the magic, the header, that every column lies inside the file, and each column's CRC32.
//
// Thread-safety: WriteTableSnapshot needs the table quiescent (no concurrent Append); the rest are
// free functions on their arguments.
#pragma once

#include <string>

#include "common/status.h"
#include "replay/dataset.h"
#include "replay/rate_limiter.h"
#include "replay/snapshot.pb.h"
#include "replay/table.h"

namespace dfc::replay {

inline constexpr char kSnapshotMagic[9] = "DFCSNAP1";

// The table's rows, ring bookkeeping and (when given) the rate limiter's counters and the
// replay's sequence state with the log LSN it covers.
Status WriteTableSnapshot(const ReplayTable& table, const std::string& path,
                          const RateLimiter* limiter, const std::string& source,
                          const SequenceState* sequence = nullptr);

// Reads a snapshot into `table`, whose dims must match and whose capacity must hold its rows (a
// snapshot of a larger ring that wrapped needs the same capacity). limiter_state, when not null,
// receives the saved counters (apply them with RateLimiter::Restore); sequence, when not null,
// the sequence state (empty, LSN 0, for a snapshot written before it was saved).
Status ReadTableSnapshot(const std::string& path, ReplayTable& table,
                         RateLimiter::State* limiter_state, SequenceState* sequence = nullptr);

// A dataset as a snapshot (capacity = rows, no online part), and back.
Status WriteDatasetSnapshot(const Dataset& dataset, const std::string& path);
// Rows in chronological order (a wrapped ring is rotated to start at its oldest row).
StatusOr<Dataset> ReadSnapshotAsDataset(const std::string& path);

// Only the header (for `dfc dataset info`).
StatusOr<SnapshotHeader> ReadSnapshotHeader(const std::string& path);

}  // namespace dfc::replay
