// RateLimiter: Reverb's MinSize and SampleToInsertRatio arithmetic as plain counters
// (docs/architecture.md section 6). It never blocks: the replay asks CanSample / CanInsert and
// decides (serve a credit later, announce can_insert = false in its status, count an over-limit
// insert); waiting belongs to the caller, which is where Reverb's design ended up too.
//
//   cursor = inserts * samples_per_insert - samples
//   CanSample(n): inserts - deletes >= min_size_to_sample  and  cursor - n >= min_diff
//   CanInsert(n): inserts + n - deletes <= min_size_to_sample  or  cursor + n * spi <= max_diff
//
// Counters count items (transitions), as Reverb's do: SPI = batch size means one learner step of
// that batch per inserted transition (FQL's online UTD of 1).
//
// Restore rule (the counters after a snapshot is loaded), explicit because Reverb's raw-counter
// restore leaves the cursor at min_diff and blocks sampling until new inserts arrive:
//   RestoreMode::kRecentre (default): items = the restored table's size, deletes = 0, and the
//   cursor
//     is placed at the middle of [min_diff, max_diff] (for MinSize, with infinite bounds: at 0), so
//     a restored replay serves samples at once, up to half the error buffer, then holds the ratio.
//   RestoreMode::kExact: the saved counters as they were (an exact resume of a paused run).
//
// Thread-safety: none; the table's owner serialises calls.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "common/status.h"

namespace dfc::replay {

struct RateLimiterOptions {
  double samples_per_insert = 1.0;
  std::int64_t min_size_to_sample = 1;
  double min_diff = -std::numeric_limits<double>::infinity();
  double max_diff = std::numeric_limits<double>::infinity();

  // Only blocks sampling until `min_size` items exist.
  static RateLimiterOptions MinSize(std::int64_t min_size);
  // Keeps samples / inserts near `samples_per_insert` within +-error_buffer of min_size * SPI.
  static StatusOr<RateLimiterOptions> SampleToInsertRatio(double samples_per_insert,
                                                          std::int64_t min_size,
                                                          double error_buffer);
  // Rejects impossible settings (Reverb's checks): SPI <= 0, min_size < 1, a range narrower than
  // 2 * max(1, SPI) (sampling and inserting would both be blocked), min_diff > min_size * SPI
  // (certain deadlock: the table can never warm up and sample).
  Status Validate() const;
  std::string DebugString() const;
};

enum class RestoreMode { kRecentre, kExact };

class RateLimiter {
 public:
  struct State {
    std::int64_t inserts = 0;
    std::int64_t samples = 0;
    std::int64_t deletes = 0;
  };

  // options must be valid (Validate()); checked.
  explicit RateLimiter(RateLimiterOptions options);

  bool CanSample(std::int64_t n) const;
  bool CanInsert(std::int64_t n) const;
  void Sample(std::int64_t n) { state_.samples += n; }
  void Insert(std::int64_t n) { state_.inserts += n; }
  void Delete(std::int64_t n) { state_.deletes += n; }

  double cursor() const;
  std::int64_t items() const { return state_.inserts - state_.deletes; }
  const State& state() const { return state_; }
  const RateLimiterOptions& options() const { return options_; }

  // See the restore rule above. table_size is the number of items the restored table holds.
  void Restore(const State& saved, std::int64_t table_size, RestoreMode mode);

 private:
  RateLimiterOptions options_;
  State state_;
};

}  // namespace dfc::replay
