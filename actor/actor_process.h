// ActorProcess: the dfc-actor role. One env and the learner's acting policy (the network the
// weights name: FQL's one-step policy or SAC's Gaussian, actor/learned_policy.h); talks to the run
// only through a transport::Bus:
//
//   policy weights   -> adopts the newest valid version (layout, checksum and NaN checked;
//                       refusals counted, the old weights kept)
//   learner status   -> collects only while the learner says "collect" (its online phase);
//                       pauses when the learner has been silent for stale_after_s (its weights
//                       are then stale: keep acting that long, then stop and say so)
//   replay status    -> pauses while the replay's limiter says can_insert = 0, or once this
//                       actor's share of the announced insert budget is spent
//   control          -> pause / resume / stop
//   eval requests    -> runs the requested episodes without exploration noise (SAC: the mode)
//                       in a separate env (no data written) and publishes an EvalResult
//   transitions      <- batches of batch_rows, stamped with the policy version, (actor id,
//                       incarnation, seq) for the replay's gap / duplicate accounting
//   replay acks      -> drops the kept batches the replay holds durably; re-sends the rest
//                       (below); its ingested_seq is what the insert-budget accounting counts
//                       as arrived
//   status           <- state, env steps, episodes, rates, policy version and its age
//
// Exploration: clip(pi(s) + N(0, noise^2)) while collecting (docs/readings.md A5); SAC's policy
// samples its own squashed Gaussian, and its runs' noise is 0 (learner::ExplorationNoise). The
// noise is the one the adopted weights carry (the learner's, from its agent and config), unless
// options.exploration_noise >= 0 (dfc actor --noise) says otherwise; the actor logs which value it
// acts with and why when it first has weights and whenever the carried value changes. Without
// weights it does not act at all ("waiting"), nor before it has heard from the replay (its insert
// budget is unknown until then: "waiting" too).
//
// Precision: the policy forward runs in the matmul_precision the adopted weights carry (the
// learner's agent.matmul_precision), unless options.matmul_precision (dfc actor
// --matmul-precision) says otherwise; evaluations use the same, and the log says which (for
// bf16_inference or an actor's own choice; fp32 from the weights is the default and goes
// unsaid), with the bf16 fallback once per process. The weights also carry what the
// learner runs (its kernel set and effective precision): an actor that runs another logs a
// warning naming both, once per learner description.
//
// Nothing lost (docs/running.md, "Nothing lost on kill -9"): every batch sent is kept in a
// ResendBuffer (resend_buffer.h) until a transport::ReplayAck says its seq is durable. A new ack
// epoch (the replay restarted; also the first ack seen) re-sends every kept batch above the new
// durable_seq in seq order (all of them when the ack has no entry for this (id, incarnation)); a
// kept batch un-acked for resend_after_s while a later seq was ingested (lost in flight) and one
// whose Write failed are re-sent too. All count as `resent`. A full buffer stops collecting
// (state "backlog", last_error says why and what to check) until acks free room: nothing is
// dropped. One replay per run: the acks of every replay_id are read as one stream of epochs.
// With sent_log set, each batch's first send is recorded there (sent_log.h).
//
// Call order: Make, then Poll in a loop (or Run until stop). Thread-safety: none; one thread.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "actor/envs/env.h"
#include "actor/learned_policy.h"
#include "actor/resend_buffer.h"
#include "actor/sent_log.h"
#include "common/nn/matmul_precision.h"
#include "common/rng.h"
#include "common/status.h"
#include "common/transport/bus.h"

namespace dfc::actor {

struct ActorProcessOptions {
  std::uint32_t id = 0;
  std::uint32_t incarnation = 0;
  std::string env;
  int batch_rows = 64;
  // >= 0: the noise std this actor explores with, whatever the weights carry; < 0: the weights'
  // (the learner's) value.
  double exploration_noise = -1.0;
  // "fp32" / "bf16_inference": the precision of this actor's policy forward (evaluations
  // included), whatever the weights carry; empty: the weights' (the learner's agent.
  // matmul_precision). Make refuses any other value.
  std::string matmul_precision;
  // Where the log lines go (the noise and precision it acts with and why, the bf16 fallback, a
  // precision or kernel set other than the learner's); empty: stderr.
  std::function<void(const std::string&)> log;
  std::uint64_t seed = 0;
  double stale_after_s = 30.0;
  double status_every_s = 0.5;
  std::string host;
  int pid = 0;
  // Batches kept until the replay acknowledges them as durable; full: the actor stops collecting.
  int resend_buffer = 512;
  // A kept batch un-acked this long while a later one was ingested is re-sent.
  double resend_after_s = 2.0;
  // Non-empty: the file each batch's first send is recorded in (sent_log.h).
  std::string sent_log;
};

struct ActorCounters {
  std::int64_t env_steps = 0;
  std::int64_t episodes = 0;
  std::int64_t successes = 0;
  std::int64_t batches_sent = 0;
  std::int64_t send_failures = 0;
  std::int64_t weights_adopted = 0;
  std::int64_t weights_rejected = 0;
  std::int64_t evaluations = 0;
  std::int64_t resent = 0;  // kept batches written again (new epoch, lost in flight, failed)
  double last_return = 0;
  std::string last_error;
};

class ActorProcess {
 public:
  static StatusOr<std::unique_ptr<ActorProcess>> Make(ActorProcessOptions options,
                                                      transport::Bus& bus);

  // One round: reads weights / status / control / eval requests, then takes one env step if
  // collecting, or waits up to `idle_wait` if not. Returns false once a stop was received.
  StatusOr<bool> Poll(std::chrono::milliseconds idle_wait = std::chrono::milliseconds(10));
  // Polls until `stop` is set or a stop command arrives; publishes a final status.
  Status Run(const std::atomic<bool>& stop);

  const std::string& state() const { return state_; }
  std::int64_t policy_version() const { return policy_version_; }
  // The noise std it collects with (-1 before the first weights) and why ("the learner's
  // weights" or "--noise").
  double exploration_noise() const { return noise_; }
  // What the policy forward runs: "<kernel set> / <precision>" (nn::DescribePrecision of the
  // request); empty before the first weights.
  const std::string& precision() const { return precision_text_; }
  const ActorCounters& counters() const { return counters_; }
  // Batches sent and not yet acknowledged as durable (kept for re-sending).
  int unacked() const { return resend_.size(); }

 private:
  ActorProcess(ActorProcessOptions options, std::unique_ptr<Env> env,
               std::unique_ptr<Env> eval_env);
  void ReadWeights();
  // Takes the noise from adopted weights (unless the options fix it) and logs a change.
  void AdoptNoise(double carried, std::int64_t version);
  // Sets the policy's precision from adopted weights (unless the options fix it); logs a change,
  // the bf16 fallback once, and a learner whose kernel set / precision differs from this actor's.
  void AdoptPrecision(const transport::PolicyWeights& w);
  void Log(const std::string& line) const;
  void ReadStatus();
  // Takes the replay's acks: drops what is durable, marks what a new epoch must get again.
  void ReadAcks();
  // Re-sends the kept batches that are due (a new epoch, a failed Write) or lost in flight.
  void Resend();
  bool ReadControl();  // false: stop
  Status MaybeEvaluate();
  Status CollectStep();
  // Sends the partial batch and keeps it; with the buffer full it waits (unless `final`: then
  // it is sent without being kept, the actor is stopping).
  Status Flush(bool final = false);
  void PublishStatus();
  std::string DecideState() const;

  ActorProcessOptions options_;
  std::unique_ptr<Env> env_;
  std::unique_ptr<Env> eval_env_;
  std::unique_ptr<LearnedPolicy> policy_;
  std::uint32_t policy_layout_ = 0;
  std::int64_t policy_version_ = -1;
  double noise_ = -1;          // what CollectStep adds
  double carried_noise_ = -1;  // what the adopted weights last carried
  // The precision asked for (the options' or the weights'), what it resolved to here, and the
  // learner's description last warned about (each said once).
  bool precision_fixed_ = false;
  nn::MatmulPrecision fixed_precision_ = nn::MatmulPrecision::kFp32;
  int requested_precision_ = -1;  // -1: none yet
  std::string precision_text_;
  std::string learner_precision_warned_;
  Rng rng_;
  std::uint64_t episode_seed_;

  std::unique_ptr<transport::Subscriber<transport::PolicyWeights>> weights_;
  std::unique_ptr<transport::Subscriber<transport::ProcessStatus>> status_in_;
  std::unique_ptr<transport::Subscriber<transport::Control>> control_;
  std::unique_ptr<transport::Subscriber<transport::EvalRequest>> eval_requests_;
  std::unique_ptr<transport::Subscriber<transport::ReplayAck>> acks_;
  std::unique_ptr<transport::Publisher<transport::TransitionBatch>> transitions_;
  std::unique_ptr<transport::Publisher<transport::ProcessStatus>> status_out_;
  std::unique_ptr<transport::Publisher<transport::EvalResult>> eval_results_;

  std::vector<transport::PolicyWeights> weights_inbox_;
  std::vector<transport::ProcessStatus> status_inbox_;
  std::vector<transport::Control> control_inbox_;
  std::vector<transport::EvalRequest> eval_inbox_;
  std::vector<transport::ReplayAck> ack_inbox_;

  // Collection state.
  std::vector<float> obs_, next_obs_, action_;
  bool episode_running_ = false;
  double episode_return_ = 0;
  transport::TransitionBatch batch_;
  std::uint64_t next_seq_ = 0;
  ResendBuffer resend_;
  std::unique_ptr<SentLog> sent_log_;

  // What the others said.
  bool learner_collect_ = false;
  bool learner_seen_ = false;
  // Whether any replay status arrived: until then the insert budget is unknown, and an actor
  // that saw the learner before the replay (discovery is slow with 64 processes) would collect
  // without limit (measured: 50,000 rows over the limit in one 64-actor launch).
  bool replay_seen_ = false;
  bool replay_can_insert_ = true;
  double insert_budget_ = 1e9;    // our share of the replay's last announced budget
  double sent_since_budget_ = 0;  // transitions collected since that announcement
  // The replay's acks for this stream: the epoch last seen, its durable and ingested seqs.
  bool ack_seen_ = false;
  std::uint64_t ack_epoch_ = 0;
  std::int64_t durable_seq_ = -1;
  std::int64_t ingested_seq_ = -1;
  bool resend_pending_ = false;  // some kept batch may be due (Entry::due)
  std::chrono::steady_clock::time_point last_stale_scan_;
  bool paused_by_control_ = false;
  std::uint64_t control_generation_ = 0;
  std::uint64_t eval_request_done_ = 0;
  transport::EvalRequest pending_eval_;  // the newest request not yet served
  std::chrono::steady_clock::time_point start_, learner_last_seen_, weights_time_, last_status_;
  std::int64_t steps_at_last_status_ = 0;
  double steps_per_s_ = 0;

  std::string state_ = "starting";
  ActorCounters counters_;
};

}  // namespace dfc::actor
