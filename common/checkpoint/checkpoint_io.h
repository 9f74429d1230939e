// Checkpoint files: writing a Checkpoint (common/checkpoint/checkpoint.proto) durably into a run
// directory, finding the latest one, reading it back with corruption detected, and the helpers
// trainers use to put tensors and counters in and take them out.
//
// Layout: RUN_DIR/checkpoints/ckpt-<step, 10 digits>.pb, each file (little-endian)
//   bytes 0-7    magic "DFCCKPT1"
//   bytes 8-15   uint64 length N of the payload
//   bytes 16-19  uint32 zlib crc32 of the payload
//   bytes 20..   the serialised Checkpoint, N bytes, and nothing after it
// Why a header around a self-describing message: Protobuf happily parses a truncated or
// bit-flipped file into a smaller, wrong message; the length and CRC turn that into an error
// before the resumed run trains on garbage.
//
// Call order: a trainer builds a Checkpoint (set step / config_text / rng_state, AddTensor,
// SetCounter), calls WriteCheckpoint every N steps; on resume it calls ReadCheckpoint(run_dir)
// and takes the pieces out with ReadTensor / GetCounter.
//
// Durability: the file is written to a dot-prefixed temp file in the same directory, fsynced,
// renamed into place and the directory fsynced, so a crash leaves the previous set of
// checkpoints or the new one, never a torn file under a ckpt- name. Then all but the newest
// `keep_last` checkpoints (by step, parsed from the name, never by string order) are deleted; the
// file just written is never deleted, even when a run restarted from an older step writes a
// checkpoint below ones already there (LatestCheckpointPath then still picks the higher step). Temp
// files that crashed writers left are deleted on the next write.
//
// Thread-safety: free functions on their arguments. One writer per run directory (two processes
// checkpointing into the same directory would prune each other's files).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/checkpoint/checkpoint.pb.h"
#include "common/status.h"

namespace dfc::checkpoint {

inline constexpr std::uint32_t kCheckpointVersion = 1;
inline constexpr char kCheckpointMagic[9] = "DFCCKPT1";

// RUN_DIR/checkpoints/ckpt-<step zero-padded to 10 digits>.pb
std::string CheckpointPath(const std::string& run_dir, std::int64_t step);

// Writes `ckpt` as RUN_DIR/checkpoints/ckpt-<step>.pb (creating the directories), then keeps only
// the newest `keep_last` checkpoints there (keep_last <= 0 keeps all). A version of 0 is written
// as kCheckpointVersion; another version than that is refused.
Status WriteCheckpoint(const Checkpoint& ckpt, const std::string& run_dir, int keep_last = 3);

// Reads a checkpoint file, or, given a directory, the latest checkpoint in DIR/checkpoints (or in
// DIR itself when it holds ckpt-*.pb files, i.e. DIR is a checkpoints directory). Every error names
// the file: not a checkpoint, truncated, CRC mismatch, unparsable, unsupported version, none found.
StatusOr<Checkpoint> ReadCheckpoint(const std::string& path);

// The path of the checkpoint with the highest step in RUN_DIR/checkpoints (or RUN_DIR itself, as
// above). Names that are not ckpt-<digits>.pb (temp files, notes) are ignored.
StatusOr<std::string> LatestCheckpointPath(const std::string& run_dir);

// Every checkpoint under RUN_DIR (as LatestCheckpointPath looks), oldest step first.
StatusOr<std::vector<std::string>> ListCheckpoints(const std::string& run_dir);

// Appends a tensor. An empty shape means 1-D of values.size(); otherwise the shape's product must
// equal values.size(), and the name must be new in `ckpt` (both programmer errors: DFC_CHECK).
void AddTensor(Checkpoint* ckpt, const std::string& name, std::span<const float> values,
               std::vector<std::int64_t> shape = {});

// The tensor named `name`, or nullptr.
const Tensor* FindTensor(const Checkpoint& ckpt, const std::string& name);

// Copies tensor `name` into `out`; an error (naming the tensor, the checkpoint's step and both
// sizes) when it is missing or holds another number of floats than out.size().
Status ReadTensor(const Checkpoint& ckpt, const std::string& name, std::span<float> out);

// Sets counter `name` to `value`, adding it if new.
void SetCounter(Checkpoint* ckpt, const std::string& name, std::int64_t value);

// Counter `name`, or an error naming it when the checkpoint has none.
StatusOr<std::int64_t> GetCounter(const Checkpoint& ckpt, const std::string& name);

}  // namespace dfc::checkpoint
