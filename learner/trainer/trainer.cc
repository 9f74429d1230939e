#include "learner/trainer/trainer.h"

#include <algorithm>

#include "common/checkpoint/checkpoint_io.h"
#include "learner/agent_checkpoint.h"

namespace dfc::learner {

Trainer::Trainer(Agent& agent, Rng& sampler, BatchSource& source, logging::MetricsLog& log,
                 TrainerOptions options, TrainerHooks hooks)
    : agent_(agent),
      sampler_(sampler),
      source_(source),
      log_(log),
      options_(std::move(options)),
      hooks_(std::move(hooks)),
      batch_(MakeBatch(agent.options().batch_size, agent.options().obs_dim,
                       agent.options().action_dim)) {
  metrics_.reserve(16);
  row_.reserve(32);
}

void Trainer::StartAt(std::int64_t step, std::string checkpoint_path) {
  step_ = step;
  window_start_ = step;
  window_ = perf::Stopwatch();
  if (!checkpoint_path.empty()) {
    checkpoint_step_ = step;
    last_checkpoint_ = std::move(checkpoint_path);
  }
}

Status Trainer::Checkpoint() {
  DFC_RETURN_IF_ERROR(checkpoint::WriteCheckpoint(
      MakeCheckpoint(agent_, sampler_, options_.config_text, step_), options_.out));
  checkpoint_step_ = step_;
  last_checkpoint_ = checkpoint::CheckpointPath(options_.out, step_);
  return Status::Ok();
}

Status Trainer::LogStep() {
  row_.clear();
  for (const auto& [name, value] : metrics_) row_.emplace_back(name, value);
  row_.emplace_back("steps_per_s", (step_ - window_start_) / std::max(1e-9, window_.Seconds()));
  if (hooks_.log_columns) hooks_.log_columns(step_, row_);
  window_ = perf::Stopwatch();
  window_start_ = step_;
  return log_.Log(step_, row_);
}

Status Trainer::Run() {
  while (step_ < options_.end_step) {
    if (hooks_.stop && hooks_.stop()) break;
    DFC_ASSIGN_OR_RETURN(auto got, source_.Next(batch_));
    if (!got) break;
    if (Status s = agent_.TrainStep(batch_, metrics_); !s.ok()) {
      return Status::Error("step " + std::to_string(step_ + 1) + ": " + s.message() +
                           ". Stopped; the last good checkpoint is " + last_checkpoint_);
    }
    ++step_;
    if ((options_.log_every > 0 && step_ % options_.log_every == 0) || step_ == options_.end_step) {
      DFC_RETURN_IF_ERROR(LogStep());
    }
    if (options_.checkpoint_every > 0 && step_ % options_.checkpoint_every == 0) {
      DFC_RETURN_IF_ERROR(Checkpoint());
    }
    if (hooks_.after_step) DFC_RETURN_IF_ERROR(hooks_.after_step(step_, row_));
  }
  if (checkpoint_step_ != step_) DFC_RETURN_IF_ERROR(Checkpoint());
  return Status::Ok();
}

}  // namespace dfc::learner
