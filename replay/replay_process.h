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
// Per-actor sequence numbers: each (actor_id, incarnation) stream starts at 0; a seq below the
// next expected one is a duplicate (dropped, counted), above it a gap (accepted, the missing
// count added). A new incarnation of an actor (the launcher restarted it) starts a new stream.
// Malformed batches (dims, checksum, NaN, non-binary masks) are rejected and counted; nothing a
// peer sends can crash the server.
//
// The online limiter counts online transitions only (the offline data is not "inserted"): the
// first online request waits for the first online transition, then SPI holds.
// The limiter never blocks the network: an insert the limiter would refuse is still stored and
// counted as over-limit, and the status says can_insert = false so actors pause
// (docs/architecture.md, "The rate limiter").
// The status also carries insert_budget, the transitions the limiter admits from now on, the
// number of actors sending (active in the last 5 s) and, for up to 32 actors, "seq/<id>": the
// next sequence number expected from each. An actor takes its share of the budget and subtracts
// the rows of its batches the replay has not ingested yet, so the overshoot stays bounded by one
// batch per actor however late statuses arrive (and a restarted replay, which knows no streams
// yet, costs no budget).
//
// It carries the limiter's call statistics too (limiter_{insert,sample}_{calls,limited,blocked_s,
// pending}, replay/rate_limiter.h): a credit the limiter refuses is a sample call held back until
// it is served, a can_insert = false an insert call held back until the next admitted insert.
//
// Snapshots: Snapshot() writes the table and limiter counters atomically (replay/snapshot.h);
// Restore() reads them back with the limiter's explicit restore rule.
//
// Call order: construct, LoadOffline and/or Restore, then Run (or Poll in a loop) on one thread.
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
#include "replay/table.h"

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
};

struct ReplayCounters {
  std::int64_t batches_received = 0;
  std::int64_t transitions_inserted = 0;
  std::int64_t rejected = 0;    // malformed batches
  std::int64_t duplicates = 0;  // batches seen twice (seq below the expected)
  std::int64_t gaps = 0;        // batches missing (seq jumped)
  std::int64_t restarts = 0;    // new incarnations of known actors
  std::int64_t over_limit = 0;  // transitions inserted while the limiter said no
  std::int64_t batches_served = 0;
  std::int64_t requests = 0;
  std::int64_t snapshots = 0;
  std::string last_error;
};

class ReplayProcess {
 public:
  static StatusOr<std::unique_ptr<ReplayProcess>> Make(ReplayProcessOptions options,
                                                       transport::Bus& bus);

  Status LoadOffline(const Dataset& dataset);
  // Reads options.snapshot_path (if it exists: returns true) into the table and limiter.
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
  bool online() const { return online_; }

 private:
  ReplayProcess(ReplayProcessOptions options, RateLimiterOptions limiter, transport::Bus& bus);
  void Ingest(const transport::TransitionBatch& b);
  void Serve();
  transport::ProcessStatus MakeStatus(const std::string& state) const;

  struct ActorStream {
    std::uint32_t incarnation = 0;
    std::uint64_t next_seq = 0;
    std::int64_t policy_version = 0;
    std::chrono::steady_clock::time_point last_seen;
  };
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
  std::map<std::uint32_t, ActorStream> actors_;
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
