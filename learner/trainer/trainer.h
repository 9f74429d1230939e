// Trainer: the training loop, the same for `dfc train` and the learner role. Each iteration
// takes a batch from its BatchSource, runs one Agent::TrainStep, and then
//   - logs the step's metrics (plus steps_per_s and the role's own columns) to the run's
//     metrics log every log_every steps and at end_step;
//   - checkpoints (agent + sampler Rng + config text, atomically) every checkpoint_every steps;
//   - calls the role's after_step hook (evaluation, weight publishing, status).
// When the loop ends — end_step reached, a stop, or the source ending — it writes a final
// checkpoint unless the last one is already at this step. A non-finite loss or gradient
// (TrainStep's error) stops the run with an error that names it, the step and the last good
// checkpoint. The failed step changed nothing in the agent (Agent::TrainStep undoes every part it
// had stepped, bitwise), so the agent is still that of the last good step: a Checkpoint() after
// the error writes it, and step() still counts only the good steps.
//
// Owns: the batch buffer and the metrics row (allocated once at construction: a step allocates
// nothing here). Borrows: the agent, the sampler Rng, the source and the metrics log, which must
// outlive it. Thread-safety: none; one thread runs the loop.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/batch.h"
#include "common/log/metrics_log.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "common/status.h"
#include "learner/agents/agent.h"
#include "learner/trainer/batch_source.h"

namespace dfc::learner {

using MetricsRow = std::vector<std::pair<std::string, double>>;

struct TrainerOptions {
  std::int64_t end_step = 0;          // the run's last step (offline + online for the learner role)
  std::int64_t log_every = 0;         // 0: log only at end_step
  std::int64_t checkpoint_every = 0;  // 0: checkpoint only when the loop ends
  std::string out;                    // run directory: checkpoints/ go under it
  std::string config_text;            // stored in every checkpoint
};

// The role's work around the loop; every hook is optional.
struct TrainerHooks {
  // Checked before each step; true ends the loop (then the final checkpoint).
  std::function<bool()> stop;
  // Appends the role's own columns to a metrics row about to be logged.
  std::function<void(std::int64_t step, MetricsRow& row)> log_columns;
  // After each step's logging and checkpoint. `row` is the last logged row. An error ends the
  // run (no final checkpoint: the error may be the disk).
  std::function<Status(std::int64_t step, const MetricsRow& row)> after_step;
};

class Trainer {
 public:
  Trainer(Agent& agent, Rng& sampler, BatchSource& source, logging::MetricsLog& log,
          TrainerOptions options, TrainerHooks hooks = {});

  // The step the run starts from (a resumed or initialised run) and, when a checkpoint of that
  // step is already in the run directory (resume), its path: the loop then does not rewrite it.
  void StartAt(std::int64_t step, std::string checkpoint_path = "");

  // Trains until end_step, a stop hook, or the source ending; then the final checkpoint.
  Status Run();

  // Writes a checkpoint of the current step now (the learner's checkpoint command).
  Status Checkpoint();

  std::int64_t step() const { return step_; }
  const StepMetrics& metrics() const { return metrics_; }
  // "none" until the first checkpoint.
  const std::string& last_checkpoint() const { return last_checkpoint_; }

 private:
  Status LogStep();

  Agent& agent_;
  Rng& sampler_;
  BatchSource& source_;
  logging::MetricsLog& log_;
  const TrainerOptions options_;
  const TrainerHooks hooks_;
  Batch batch_;
  StepMetrics metrics_;
  MetricsRow row_;
  std::int64_t step_ = 0;
  std::int64_t checkpoint_step_ = -1;
  std::string last_checkpoint_ = "none";
  perf::Stopwatch window_;
  std::int64_t window_start_ = 0;
};

}  // namespace dfc::learner
