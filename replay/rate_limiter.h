// RateLimiter: Reverb's MinSize and SampleToInsertRatio arithmetic as plain counters
// (docs/architecture.md, "The rate limiter"). It never blocks: the replay asks CanSample /
// CanInsert and decides (serve a credit later, announce can_insert = false in its status, count an
// over-limit insert); waiting belongs to the caller, which is where Reverb's design ended up too.
//
//   cursor = inserts * samples_per_insert - samples
//   CanSample(n): inserts - deletes >= min_size_to_sample  and  cursor - n >= min_diff
//   CanInsert(n): inserts + n - deletes <= min_size_to_sample  or  cursor + n * spi <= max_diff
//
// Counters count items (transitions), as Reverb's do: SPI = batch size means one learner step of
// that batch per inserted transition (FQL's online UTD of 1).
//
// Call statistics (Reverb's RateLimiterInfo: per kind of call, how many completed, how many had
// waited on the limiter first and for how long): since the limiter does not wait itself, the
// caller says when it holds a call back (InsertBlocked / SampleBlocked, after Can* said no); the
// next Insert / Sample that goes through within the limit ends that wait. One wait at a time per
// kind: the caller holds back at most one call of each (the replay serves its learners in turn,
// and its actors pause together). Times are the caller's steady_clock readings, so a test can
// drive them.
//
// Restore rule (the counters after a snapshot is loaded), explicit because Reverb's raw-counter
// restore leaves the cursor at min_diff and blocks sampling until new inserts arrive:
//   RestoreMode::kRecentre (default): items = the online transitions the restored table has
//     received (offline rows are never items), deletes = 0, and the cursor is placed at the
//     middle of [min_diff, max_diff] (for MinSize, with infinite bounds: at 0), so a restored
//     replay serves samples at once, up to half the error buffer, then holds the ratio.
//   RestoreMode::kExact: the saved counters as they were (an exact resume of a paused run).
// Call statistics are not saved: a restored limiter starts them at zero.
//
// Thread-safety: none; the table's owner serialises calls.
#pragma once

#include <chrono>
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

// Reverb's RateLimiterCallStats for one kind of call (inserts or samples), at one moment.
struct RateLimiterCallStats {
  std::int64_t completed = 0;   // calls committed (Insert / Sample)
  std::int64_t limited = 0;     // of those, the calls that had waited on the limiter first
  double completed_wait_s = 0;  // the total time those waits lasted
  bool pending = false;         // a call is held back now
  double pending_wait_s = 0;    // how long it has waited so far (0 when none is)

  // Seconds blocked per completed call, the wait still open included (0 before any call).
  double BlockedPerCallS() const;
};

// Reverb's RateLimiterInfo: the settings, the counters and the call statistics.
struct RateLimiterInfo {
  RateLimiterOptions options;
  double cursor = 0;
  RateLimiterCallStats insert_stats;
  RateLimiterCallStats sample_stats;
};

class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;

  struct State {
    std::int64_t inserts = 0;
    std::int64_t samples = 0;
    std::int64_t deletes = 0;
  };

  // options must be valid (Validate()); checked.
  explicit RateLimiter(RateLimiterOptions options);

  // Whether `n` more samples keep the cursor >= min_diff, once min_size_to_sample items exist.
  // Changes nothing.
  bool CanSample(std::int64_t n) const;
  // Whether `n` more inserts keep the cursor <= max_diff, or the table is still warming up (it
  // holds at most min_size_to_sample items after them). Changes nothing.
  bool CanInsert(std::int64_t n) const;

  // Commits `n` samples (the caller has served them; it should have asked CanSample(n), but a
  // commit is never refused: the cursor may pass min_diff). Counts one completed sample call and
  // ends a sample wait open since SampleBlocked, its length `now` minus its start.
  void Sample(std::int64_t n, Clock::time_point now);
  void Sample(std::int64_t n) { Sample(n, Clock::now()); }
  // Commits `n` inserts (stored by the caller, whatever the limiter says). Counts one completed
  // insert call; when the insert was within the limit (CanInsert(n) before it), it also ends an
  // insert wait open since InsertBlocked. An over-limit insert (one already in flight when the
  // caller paused its sources) leaves the wait open: the sources are still held back.
  void Insert(std::int64_t n, Clock::time_point now);
  void Insert(std::int64_t n) { Insert(n, Clock::now()); }
  // Items left the table (evicted): items() drops, the cursor does not move.
  void Delete(std::int64_t n) { state_.deletes += n; }

  // The caller holds a sample / insert call back at `now` because CanSample / CanInsert said no.
  // Opens that kind's wait at `now`; while one is open, changes nothing (the wait keeps its
  // start). Precondition: `now` not before the last time passed to this limiter (steady_clock).
  void SampleBlocked(Clock::time_point now);
  void InsertBlocked(Clock::time_point now);

  double cursor() const;
  std::int64_t items() const { return state_.inserts - state_.deletes; }
  const State& state() const { return state_; }
  const RateLimiterOptions& options() const { return options_; }
  // The settings, counters and call statistics, pending waits measured up to `now`.
  RateLimiterInfo Info(Clock::time_point now) const;

  // See the restore rule above. received: the online transitions the restored table has received
  // (ReplayTable::total_appended).
  // Resets the call statistics.
  void Restore(const State& saved, std::int64_t received, RestoreMode mode);

 private:
  // One kind of call's statistics; a wait is open while `pending` (since `pending_since`).
  struct Calls {
    std::int64_t completed = 0;
    std::int64_t limited = 0;
    Clock::duration completed_wait{};
    bool pending = false;
    Clock::time_point pending_since;

    void Block(Clock::time_point now);
    void Complete(Clock::time_point now, bool ends_wait);
    RateLimiterCallStats Stats(Clock::time_point now) const;
  };

  RateLimiterOptions options_;
  State state_;
  Calls inserts_;
  Calls samples_;
};

}  // namespace dfc::replay
