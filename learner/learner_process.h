// LearnerProcess: the dfc-learner role. The training loop is the Trainer's (the same as
// `dfc train`'s), fed by a CreditedBatchSource over a transport::Bus; this class adds the role's
// traffic around it:
//
//   sample batches  <- the replay's, through the credit protocol (CreditedBatchSource): `prefetch`
//                      credits are kept outstanding, so in steady state a batch is waiting
//   weights         -> every publish_every steps (and at start and end), version-stamped:
//                      versions strictly increase, also across restarts (the last published
//                      version is kept in RUN_DIR/published_version, written atomically); they
//                      carry the run's exploration noise (learner::ExplorationNoise), which
//                      actors act with unless told otherwise
//   eval requests   -> every eval_every steps, at the offline -> online switch and at the end;
//                      results from every live actor are combined into one RUN_DIR/eval.csv row
//                      (EvalAggregator)
//   status          -> state, step, phase ("collect" = 1 in the online phase: actors collect
//                      then), steps/s, losses, policy version
//   checkpoints     -> RUN_DIR/checkpoints every checkpoint_every steps and at the end; Make
//                      with resume = true continues the run from the latest one
//   RUN_DIR/phases.json {"offline_steps": N, "online_steps": M}, for reports and plots
//   RUN_DIR/config.txt  the effective config (learner::ResolvedRunConfig: exploration_noise and
//                       online_warmup as this run uses them, never -1), written unless resuming
//
// The run's setup (agent, run directory, resume / init_from, config.txt, the logs at the resume
// offset, the Trainer's options) is TrainingRun's (learner/trainer/training_run.h), the same as
// `dfc train`'s.
//
// The offline phase (offline_steps) samples the offline data without limit; the online phase
// (online_steps) asks with online = true, so the replay's rate limiter holds one gradient step
// per inserted transition (docs/architecture.md, "The rate limiter" and "Offline to online").
//
// A NaN / Inf loss or gradient stops the run with an error naming it and the step, keeping the
// last good checkpoint (the failed step changed nothing: Agent::TrainStep). No replay batch
// for 0.5 s: the learner says "waiting" in its status, asks again for its credits every 2 s, and
// keeps waiting (a restarted replay resumes the run; trainer/credited_batch_source.cc).
//
// Call order: Make, then Run (one thread). Thread-safety: none.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/log/metrics_log.h"
#include "common/status.h"
#include "common/transport/bus.h"
#include "learner/agents/agent.h"
#include "learner/config.pb.h"
#include "learner/trainer/credited_batch_source.h"
#include "learner/trainer/eval_aggregator.h"
#include "learner/trainer/trainer.h"
#include "learner/trainer/training_run.h"

namespace dfc::learner {

struct LearnerProcessOptions {
  RunConfig config;  // agent, seed, log_every, checkpoint_every, eval_every, eval_episodes
  int obs_dim = 0;
  int action_dim = 0;
  std::int64_t offline_steps = 0;
  std::int64_t online_steps = 0;
  int prefetch = 4;
  std::int64_t publish_every = 100;
  std::string out;  // run directory
  bool resume = false;
  // Without resume: start from this checkpoint (a file, or a run directory's latest), e.g. the
  // end of a `dfc train` run, instead of fresh networks. Its step counts toward offline_steps:
  // a checkpoint at or past offline_steps goes straight online. The agent and network shapes
  // must match the config's; the checkpoint's own config is not read.
  std::string init_from;
  double eval_timeout_s = 120;  // waiting for the last results of a request
  // An actor whose status has been silent this long (it publishes every 0.5 s) counts as gone:
  // it is asked for no more evaluations and owes nothing to those pending, so a dead actor no
  // supervisor restarts holds an evaluation for this long, not for eval_timeout_s.
  double actor_silence_s = 5;
  double status_every_s = 0.5;
  std::uint32_t id = 0;
  std::string host;
  int pid = 0;
  bool progress = true;  // evaluation lines and the final "done" line on stderr
};

class LearnerProcess {
 public:
  static StatusOr<std::unique_ptr<LearnerProcess>> Make(LearnerProcessOptions options,
                                                        transport::Bus& bus);
  // Trains until offline_steps + online_steps, `stop`, or a stop command. Returns the error that
  // ended the run early, if any.
  Status Run(const std::atomic<bool>& stop);

  std::int64_t step() const { return trainer_ ? trainer_->step() : run_->start_step(); }
  std::int64_t published_version() const { return published_version_; }
  Agent& agent() { return run_->agent(); }

 private:
  explicit LearnerProcess(LearnerProcessOptions options);
  Status Publish();
  Status RequestEvaluation();
  // Logs the evaluations that are done; with final_wait, waits up to eval_timeout_s for all.
  Status CollectEvalResults(bool final_wait);
  // After each step: weights, evaluation requests and results, status.
  Status AfterStep(std::int64_t step);
  void ReadStatusAndControl();
  void PublishStatus(const std::string& state);
  bool stopping(const std::atomic<bool>& stop) const {
    return stop.load(std::memory_order_relaxed) || stop_requested_;
  }
  bool online() const { return step() >= options_.offline_steps; }

  const LearnerProcessOptions options_;  // config resolved (ResolvedRunConfig) before it is stored
  const std::int64_t total_steps_;       // offline_steps + online_steps
  std::unique_ptr<TrainingRun> run_;     // the agent, its sampler (kRemoteSamplerSeed), the logs
  std::int64_t published_version_ = 0;

  std::unique_ptr<transport::Publisher<transport::PolicyWeights>> weights_;
  std::unique_ptr<transport::Publisher<transport::ProcessStatus>> status_out_;
  std::unique_ptr<transport::Subscriber<transport::ProcessStatus>> status_in_;
  std::unique_ptr<transport::Subscriber<transport::Control>> control_;
  std::unique_ptr<transport::Publisher<transport::EvalRequest>> eval_requests_;
  std::unique_ptr<transport::Subscriber<transport::EvalResult>> eval_results_;
  std::unique_ptr<CreditedBatchSource> source_;
  std::unique_ptr<Trainer> trainer_;  // made by Run (its hooks see Run's stop flag)
  const std::atomic<bool>* stop_ = nullptr;

  transport::PolicyWeights outgoing_;
  std::vector<transport::ProcessStatus> statuses_in_;
  std::vector<transport::EvalResult> results_in_;
  EvalAggregator evals_;
  struct ActorSeen {
    std::string state;
    std::uint32_t incarnation = 0;
    std::chrono::steady_clock::time_point heard;  // its last status
  };
  // Actors silent for actor_silence_s: state "silent", released from pending evaluations.
  void ForgetSilentActors();
  std::map<std::uint32_t, ActorSeen> actors_;  // from their status
  std::uint64_t control_generation_ = 0;
  bool stop_requested_ = false;
  std::int64_t rejected_seen_ = 0;

  logging::MetricsLog* eval_log_ = nullptr;  // run_'s
  std::chrono::steady_clock::time_point start_, last_status_, window_start_;
  std::int64_t window_steps_ = 0;
  double steps_per_s_ = 0;
  std::string last_error_;
};

}  // namespace dfc::learner
