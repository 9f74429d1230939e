// TrainingRun: the setup `dfc train` and the learner role share, from a config to a Trainer ready
// to start. Make does, in this order:
//   1. makes the agent (AgentOptionsFromConfig, MakeAgent) and the sampler Rng;
//   2. creates the run directory;
//   3. resume: restores agent and sampler from the run's latest checkpoint and starts at its
//      step; otherwise, with init_from, restores them from that checkpoint (its step counts, the
//      run's files start afresh), and writes RUN_DIR/config.txt (WriteRunConfigFile);
//   4. opens RUN_DIR/metrics.{csv,jsonl}, on resume dropping the rows after the checkpoint's step.
// The evaluation log (RUN_DIR/eval.{csv,jsonl}) opens on the first OpenEvalLog, at the same
// resume offset, so a run that never evaluates writes none. MakeTrainer maps the config to
// TrainerOptions (log_every, checkpoint_every, the config text every checkpoint stores) and
// starts the Trainer at the run's first step.
//
// The config must be resolved already (learner::ResolvedRunConfig): config.txt and the
// checkpoints record it as given.
//
// Owns: the agent, the sampler Rng, the logs; the Trainer it makes borrows them, so the run must
// outlive it. Nothing here runs per step: the Trainer's loop allocates nothing (trainer.h).
// Thread-safety: none; one thread sets up and trains.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/log/metrics_log.h"
#include "common/rng.h"
#include "common/status.h"
#include "learner/agents/agent.h"
#include "learner/config.pb.h"
#include "learner/trainer/batch_source.h"
#include "learner/trainer/trainer.h"

namespace dfc::learner {

struct TrainingRunOptions {
  RunConfig config;  // resolved (ResolvedRunConfig)
  int obs_dim = 0;
  int action_dim = 0;
  std::string out;  // the run directory
  bool resume = false;
  // Without resume: start from this checkpoint (a file, or a run directory's latest) instead of
  // fresh networks. The agent and its network shapes must match the config's.
  std::string init_from;
  // The sampler Rng's seed before any restore: TableSamplerSeed(config.seed()) for `dfc train`,
  // kRemoteSamplerSeed for the learner role (learner/trainer/run_seeds.h).
  std::uint64_t sampler_seed = 0;
};

// What a failed TrainingRun::Make was the fault of, so a command can pick its exit code
// (docs/architecture.md "Conventions": 2 a usage error, 1 a runtime failure).
enum class SetupFault {
  kNone,
  kConfig,  // the options: the agent cannot be made from them, --init-from does not fit it
  kWorld,   // the files: the run directory, its checkpoint, config.txt, the logs
};

class TrainingRun {
 public:
  // `fault`, when given, says whose an error is (kNone on success).
  static StatusOr<std::unique_ptr<TrainingRun>> Make(TrainingRunOptions options,
                                                     SetupFault* fault = nullptr);

  // RUN_DIR/config.txt: the effective config a run writes and `--resume` reads back.
  static std::string ConfigPath(const std::string& out);

  // RUN_DIR/eval.{csv,jsonl}, opened on the first call (resume: at the run's offset).
  StatusOr<logging::MetricsLog*> OpenEvalLog();

  // A Trainer over `source` to end_step, at start_step (and, resumed, knowing its checkpoint).
  std::unique_ptr<Trainer> MakeTrainer(BatchSource& source, std::int64_t end_step,
                                       TrainerHooks hooks = {});

  const RunConfig& config() const { return options_.config; }
  const std::string& out() const { return options_.out; }
  bool resumed() const { return options_.resume; }
  Agent& agent() { return *agent_; }
  Rng& sampler() { return sampler_; }
  logging::MetricsLog& metrics_log() { return *metrics_log_; }
  // Lines for the caller's log, each once: the bf16 fallback (matmul_precision bf16_inference on
  // a kernel set without bf16) and a restored checkpoint whose kernel set or precision differs
  // from this host's (learner/checkpoint_numerics.h).
  const std::vector<std::string>& notices() const { return notices_; }
  // The step training starts after: 0, the resumed checkpoint's, or init_from's.
  std::int64_t start_step() const { return start_step_; }
  // The resumed checkpoint's path; empty when not resuming.
  const std::string& start_checkpoint() const { return start_checkpoint_; }

 private:
  explicit TrainingRun(TrainingRunOptions options);
  // The logs' resume offset: the first step after the checkpoint, when resuming.
  std::optional<std::int64_t> ResumeStep() const;

  const TrainingRunOptions options_;
  std::unique_ptr<Agent> agent_;
  Rng sampler_;
  std::int64_t start_step_ = 0;
  std::string start_checkpoint_;
  std::vector<std::string> notices_;
  std::unique_ptr<logging::MetricsLog> metrics_log_;
  std::unique_ptr<logging::MetricsLog> eval_log_;
};

}  // namespace dfc::learner
