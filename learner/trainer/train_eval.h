// TrainEval: `dfc train`'s evaluation during training, when the run's env is one dfc simulates:
// eval_episodes episodes of the agent's current acting policy (deterministic) every eval_every
// steps and at the last step, logged to RUN_DIR/eval.{csv,jsonl} (the shared columns of
// learner/trainer/eval_columns.h, then eval_seconds). Its episodes come from a seed stream of
// their own (TrainEvalSeed, learner/trainer/run_seeds.h), so evaluating never changes the
// training run and a resumed run evaluates as the uninterrupted one would.
//
// With eval_every 0, no env, or an env dfc does not simulate (e.g. a D4RL name), it evaluates
// nothing and writes no eval log. An env whose dims differ from the dataset's is an error.
//
// Borrows the TrainingRun (its agent, config and eval log), which must outlive it; owns the env and
// the acting policy. An evaluation allocates (it is not a training step). Thread-safety: none.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "actor/envs/env.h"
#include "actor/learned_policy.h"
#include "common/log/metrics_log.h"
#include "common/status.h"
#include "learner/trainer/training_run.h"

namespace dfc::learner {

class TrainEval {
 public:
  static StatusOr<std::unique_ptr<TrainEval>> Make(TrainingRun& run);

  // Whether step `step` of a run ending at `last` evaluates.
  bool Due(std::int64_t step, std::int64_t last) const;

  // Evaluates the agent's current policy at `step` and logs it; returns the summary line for the
  // terminal ("eval step S: success X +- Y, return R (N eps)").
  StatusOr<std::string> Run(std::int64_t step);

 private:
  explicit TrainEval(TrainingRun& run) : run_(run) {}

  TrainingRun& run_;
  std::unique_ptr<actor::Env> env_;  // null: nothing to evaluate in
  std::unique_ptr<actor::LearnedPolicy> policy_;
  logging::MetricsLog* log_ = nullptr;
};

}  // namespace dfc::learner
