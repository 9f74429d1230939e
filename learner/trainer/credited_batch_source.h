// CreditedBatchSource: the learner role's batches — the replay server's samples over a
// transport::Bus, through the credit protocol. The learner keeps `prefetch` credits outstanding
// (a SampleRequest says how many more batches it may be sent), so in steady state a batch is
// already waiting when a step ends; each batch received uses one credit. In the online phase the
// requests say online = true, and the replay's rate limiter then holds one gradient step per
// inserted transition (docs/architecture.md).
//
// A batch that fails Validate (dims, rows, checksum) is counted as rejected and replaced; a gap
// in the batch sequence numbers is counted as skipped. While no batch arrives, the source
//   - re-asks for credits every 2 s (a restarted replay has forgotten them; it caps them),
//   - says "waiting" in state() after 0.5 s,
//   - calls the role's `while_waiting` hook (status, control, evaluation results),
// and returns false from Next when `stopped` turns true.
//
// Owns its two endpoints and one inbox message (reused: no allocation per batch once warm).
// Thread-safety: none; the Trainer's thread calls Next.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/transport/bus.h"
#include "learner/trainer/batch_source.h"

namespace dfc::learner {

struct CreditedBatchSourceOptions {
  std::uint32_t learner_id = 0;
  int prefetch = 4;  // credits kept outstanding, 1..8 (the sample-batch topic keeps 8)
  int batch_size = 0;
  int obs_dim = 0;
  int action_dim = 0;
  std::function<bool()> online;           // the phase requests are made in
  std::function<bool()> stopped;          // true: Next gives up waiting
  std::function<Status()> while_waiting;  // the role's work while it waits (optional)
};

class CreditedBatchSource final : public BatchSource {
 public:
  static StatusOr<std::unique_ptr<CreditedBatchSource>> Make(CreditedBatchSourceOptions options,
                                                             transport::Bus& bus);

  StatusOr<bool> Next(Batch& batch) override;

  const std::string& state() const { return state_; }  // "starting", "running" or "waiting"
  std::int64_t rejected() const { return rejected_; }
  std::int64_t skipped() const { return skipped_; }
  const std::string& last_rejection() const { return last_rejection_; }
  // Seconds spent waiting for batches since the start (the status's wait_s).
  double wait_seconds() const { return wait_s_; }

 private:
  explicit CreditedBatchSource(CreditedBatchSourceOptions options);
  Status RequestCredits();

  const CreditedBatchSourceOptions options_;
  std::unique_ptr<transport::Publisher<transport::SampleRequest>> requests_;
  std::unique_ptr<transport::Subscriber<transport::SampleBatch>> batches_;
  std::vector<transport::SampleBatch> inbox_;
  int outstanding_ = 0;
  std::uint64_t request_seq_ = 0;
  std::uint64_t next_seq_ = 0;
  std::int64_t rejected_ = 0;
  std::int64_t skipped_ = 0;
  double wait_s_ = 0;
  std::string state_ = "starting";
  std::string last_rejection_;
};

}  // namespace dfc::learner
