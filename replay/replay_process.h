// ReplayProcess: the dfc-replay role. Owns the replay table (offline dataset + online FIFO ring)
// and the rate limiter, and talks to the rest of the run only through a transport::Bus:
//
//   transitions  (any number of actors) -> validated, de-duplicated per actor, appended
//   sample requests (credits)           -> at most that many sample batches, when the limiter
//                                          allows (online phase only; offline: unlimited);
//                                          outstanding credits are capped at the sample-batch
//                                          topic's depth (8), a learner's maximum prefetch
//   status (every status_every_s, and at  -> sizes, counters, limiter cursor, can_insert
//   once when can_insert changes)
//
// Per-actor sequence numbers (replay/sequence_streams.h): each (actor_id, incarnation) stream
// keeps the highest seq seen and the seqs missing below it. A missing seq is accepted when it
// comes (a re-send fills the gap), any other seq seen before is a duplicate (dropped, counted).
// A new incarnation of an actor (the launcher restarted it) starts a new stream; the older
// incarnation's late batches are refused. The streams are in the snapshot, so a restarted replay
// still refuses duplicates.
// Malformed batches (dims, checksum, NaN, non-binary masks) are rejected and counted; nothing a
// peer sends can crash the server.
//
// The online limiter counts online transitions only (the offline data is not "inserted"): the
// first online request waits for the first online transition, then SPI holds.
// The limiter never blocks the network: an insert the limiter would refuse is still stored and
// counted as over-limit, and the status says can_insert = false so actors pause
// (docs/architecture.md, "The rate limiter").
// The status also carries insert_budget, the transitions the limiter admits from now on, and the
// number of actors sending (active in the last 5 s). An actor takes its share of the budget and
// subtracts the rows of its batches the replay has not ingested yet (the ack's ingested_seq), so
// the overshoot stays bounded by one batch per actor however late statuses arrive.
//
// It carries the limiter's call statistics too (limiter_{insert,sample}_{calls,limited,blocked_s,
// pending}, replay/rate_limiter.h): a credit the limiter refuses is a sample call held back until
// it is served, a can_insert = false an insert call held back until the next admitted insert.
//
// The write-ahead log (options.wal.dir; empty: off; replay/wal.h, docs/architecture.md,
// "Nothing lost on kill -9"): an accepted batch is appended to the log before it reaches the
// table (a batch the log refuses is not ingested: counted, and the actor re-sends it; the writer,
// which refuses everything after an I/O error, is replaced by a new one on the same files). Poll
// group-fsyncs it (MaybeSync) every round; a failed fsync is an error of Poll (the replay exits
// and restarts from its snapshot and log: what was not durable is still kept by the actors).
//
// Acks (transport::ReplayAck, a random non-zero epoch per ReplayProcess): per stream the largest
// s such that every seq <= s is durable (fsynced in the log or in a snapshot; without the log,
// durable = false and the contiguous ingested watermark) and the highest seq ingested. Published
// after each durable advance, with every status, and while online after traffic at the budget
// cadence (5 ms).
//
// Snapshots: Snapshot() rotates the log, writes the table, limiter counters, sequence state and
// the log LSN it covers atomically (replay/snapshot.h), then drops the log segments it covers.
// Restore() reads the snapshot back with the limiter's explicit restore rule, then replays the
// log after that LSN through the same ingest path (without re-logging) and opens the log for
// appending; it prints the recovery report on stderr.
//
// Call order: construct, LoadOffline (the offline rows, when the snapshot does not hold them),
// then Restore, then Run (or Poll in a loop) on one thread. With the log on, a first Poll without
// Restore recovers the log first (it never appends to a log it has not read).
// Thread-safety: none; one thread drives the server.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/rng.h"
#include "common/status.h"
#include "common/transport/bus.h"
#include "replay/dataset.h"
#include "replay/rate_limiter.h"
#include "replay/sequence_streams.h"
#include "replay/table.h"
#include "replay/wal.h"

namespace dfc::replay {

struct ReplayProcessOptions {
  std::uint32_t id = 0;
  int obs_dim = 0;
  int action_dim = 0;
  std::int64_t capacity = 1'000'000;  // rows, offline + online
  // The online phase's limiter, in transitions (SPI = batch size: one gradient step per
  // inserted transition, FQL's online UTD of 1).
  double samples_per_insert = 256;
  std::int64_t min_size = 1;
  double error_buffer = 256.0 * 16;  // +-16 learner steps of slack either way
  double status_every_s = 0.5;
  std::string snapshot_path;    // empty: no snapshots
  double snapshot_every_s = 0;  // 0: only when asked (Snapshot())
  std::uint64_t seed = 0;
  std::string host;
  int pid = 0;
  bool print_summary = true;  // Run ends with the counters on one stderr line
  WalOptions wal;             // the write-ahead log; wal.dir empty: no log
};

struct ReplayCounters {
  std::int64_t batches_received = 0;
  std::int64_t transitions_inserted = 0;
  std::int64_t rejected = 0;     // malformed batches
  std::int64_t duplicates = 0;   // batches held already (seq seen before)
  std::int64_t gaps = 0;         // batches missing now (seq jumped, not re-sent since)
  std::int64_t gaps_filled = 0;  // missing batches that came later (re-sends)
  std::int64_t restarts = 0;     // new incarnations of known actors
  std::int64_t over_limit = 0;   // transitions inserted while the limiter said no
  std::int64_t batches_served = 0;
  std::int64_t requests = 0;
  std::int64_t snapshots = 0;
  std::int64_t wal_failed = 0;         // batches not ingested because the log refused them
  std::int64_t wal_recovered = 0;      // batches replayed from the log at Restore
  std::int64_t wal_torn = 0;           // torn tail records dropped at Restore
  std::int64_t wal_corrupt_bytes = 0;  // bytes skipped as corrupt at Restore
  std::int64_t acks = 0;               // ReplayAck messages published
  std::string last_error;
};

class ReplayProcess {
 public:
  static StatusOr<std::unique_ptr<ReplayProcess>> Make(ReplayProcessOptions options,
                                                       transport::Bus& bus);

  Status LoadOffline(const Dataset& dataset);
  // Reads options.snapshot_path (if it exists) into the table, limiter and streams, then the log
  // after the snapshot (options.wal.dir). Returns whether either held anything.
  StatusOr<bool> Restore();
  Status Snapshot();

  // One round: waits up to `wait` for traffic, ingests transitions, serves credits, publishes
  // status and snapshots when due. Returns whether anything was done.
  StatusOr<bool> Poll(std::chrono::milliseconds wait);
  // Publishes a final status with `state` (e.g. "stopped").
  void PublishStatus(const std::string& state);

  // The role's life after loading: Poll until `stop`, then a final snapshot (when a snapshot
  // path is set), the "stopped" status and, with options.print_summary, the counters on one stderr
  // line.
  Status Run(const std::atomic<bool>& stop);
  // "transitions_inserted N batches_served N rejected N ..." (the counters and the limiter's).
  std::string Summary() const;

  const ReplayCounters& counters() const { return counters_; }
  const ReplayTable& table() const { return *table_; }
  const RateLimiter& limiter() const { return limiter_; }
  const SequenceStreams& streams() const { return streams_; }
  std::uint64_t epoch() const { return epoch_; }
  bool online() const { return online_; }

 private:
  ReplayProcess(ReplayProcessOptions options, RateLimiterOptions limiter, transport::Bus& bus);
  // recovered_lsn > 0: a record replayed from the log (not logged again).
  void Ingest(const transport::TransitionBatch& b, std::uint64_t recovered_lsn = 0);
  void Serve();
  transport::ProcessStatus MakeStatus(const std::string& state) const;
  // Replays the log after covered_lsn_ and opens it for appending.
  Status OpenLog();
  // After an append failed: a new writer on the same log (at most every kReopenLogEveryS).
  void ReopenLog(std::chrono::steady_clock::time_point now);
  // Syncs the log when due; publishes an ack when the durable LSN advanced.
  Status SyncLog(std::chrono::steady_clock::time_point now);
  void PublishAck();
  struct Credits {
    int credits = 0;
    int batch_size = 0;
    std::uint64_t next_seq = 0;
  };

  ReplayProcessOptions options_;
  std::unique_ptr<ReplayTable> table_;
  RateLimiter limiter_;
  bool online_ = false;
  Rng rng_;
  std::unique_ptr<transport::Subscriber<transport::TransitionBatch>> transitions_;
  std::unique_ptr<transport::Subscriber<transport::SampleRequest>> requests_;
  std::unique_ptr<transport::Publisher<transport::SampleBatch>> batches_;
  std::unique_ptr<transport::Publisher<transport::ProcessStatus>> status_;
  std::unique_ptr<transport::Publisher<transport::ReplayAck>> ack_out_;
  SequenceStreams streams_;
  std::map<std::uint32_t, std::chrono::steady_clock::time_point> last_seen_;  // per actor
  std::unique_ptr<WalWriter> wal_;  // null: no log, not read yet, or down after an error
  bool log_read_ = false;           // recovery ran (OpenLog)
  std::uint64_t last_logged_lsn_ = 0;
  std::chrono::steady_clock::time_point log_down_since_;
  std::uint64_t covered_lsn_ = 0;  // the log LSN the last snapshot (written or read) covers
  std::uint64_t acked_durable_lsn_ = 0;
  transport::TransitionBatch recovered_;
  std::uint64_t epoch_ = 0;
  transport::ReplayAck ack_;
  std::map<std::uint32_t, Credits> learners_;
  std::vector<transport::TransitionBatch> inbox_;
  std::vector<transport::SampleRequest> request_inbox_;
  Batch batch_;
  int batch_rows_ = 0;
  transport::SampleBatch outgoing_;
  ReplayCounters counters_;
  std::chrono::steady_clock::time_point start_, last_status_, last_snapshot_;
  std::int64_t inserted_at_last_status_ = 0;
  double insert_rate_ = 0;
  bool announced_can_insert_ = true;
};

}  // namespace dfc::replay
