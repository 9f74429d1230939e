#include "learner/trainer/training_run.h"

#include <filesystem>
#include <optional>
#include <system_error>
#include <utility>

#include "common/checkpoint/checkpoint_io.h"
#include "common/nn/precision_notice.h"
#include "learner/agent_checkpoint.h"
#include "learner/agent_options.h"
#include "learner/checkpoint_numerics.h"
#include "learner/config.h"

namespace dfc::learner {

TrainingRun::TrainingRun(TrainingRunOptions options)
    : options_(std::move(options)), sampler_(options_.sampler_seed) {}

std::string TrainingRun::ConfigPath(const std::string& out) {
  return (std::filesystem::path(out) / "config.txt").string();
}

std::optional<std::int64_t> TrainingRun::ResumeStep() const {
  return options_.resume ? std::optional<std::int64_t>(start_step_ + 1) : std::nullopt;
}

StatusOr<std::unique_ptr<TrainingRun>> TrainingRun::Make(TrainingRunOptions options,
                                                         SetupFault* fault) {
  SetupFault ignored = SetupFault::kNone;
  SetupFault& blame = fault != nullptr ? *fault : ignored;
  blame = SetupFault::kConfig;
  std::unique_ptr<TrainingRun> run(new TrainingRun(std::move(options)));
  const TrainingRunOptions& o = run->options_;
  DFC_ASSIGN_OR_RETURN(run->agent_,
                       MakeAgent(AgentOptionsFromConfig(o.config, o.obs_dim, o.action_dim)));
  const nn::MatmulPrecision precision = run->agent_->options().matmul_precision;
  if (auto notice = nn::TakePrecisionFallbackNotice(precision)) run->notices_.push_back(*notice);

  blame = SetupFault::kWorld;
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) {
    return Status::Error("cannot create the run directory " + o.out + ": " + ec.message() +
                         " (give --out a directory you can write)");
  }
  if (o.resume) {
    DFC_ASSIGN_OR_RETURN(auto ckpt, checkpoint::ReadCheckpoint(o.out));
    DFC_RETURN_IF_ERROR(RestoreCheckpoint(ckpt, *run->agent_, run->sampler_));
    run->start_step_ = ckpt.step();
    run->start_checkpoint_ = checkpoint::CheckpointPath(o.out, ckpt.step());
    if (auto w = NumericsMismatch(ckpt, precision, "--resume " + o.out)) {
      run->notices_.push_back(*w);
    }
  } else {
    if (!o.init_from.empty()) {
      DFC_ASSIGN_OR_RETURN_CTX(auto ckpt, checkpoint::ReadCheckpoint(o.init_from), "--init-from");
      blame = SetupFault::kConfig;
      DFC_RETURN_IF_ERROR_CTX(
          RestoreCheckpoint(ckpt, *run->agent_, run->sampler_),
          "--init-from " + o.init_from +
              ": the checkpoint does not fit this run's agent (give the same --agent, presets and "
              "network sizes as the run that wrote it)");
      blame = SetupFault::kWorld;
      run->start_step_ = ckpt.step();
      if (auto w = NumericsMismatch(ckpt, precision, "--init-from " + o.init_from)) {
        run->notices_.push_back(*w);
      }
    }
    DFC_RETURN_IF_ERROR(WriteRunConfigFile(o.config, ConfigPath(o.out)));
  }
  DFC_ASSIGN_OR_RETURN(auto metrics,
                       logging::MetricsLog::Open(o.out, "metrics", o.resume, run->ResumeStep()));
  run->metrics_log_ = std::make_unique<logging::MetricsLog>(std::move(metrics));
  blame = SetupFault::kNone;
  return run;
}

StatusOr<logging::MetricsLog*> TrainingRun::OpenEvalLog() {
  if (!eval_log_) {
    DFC_ASSIGN_OR_RETURN(
        auto log, logging::MetricsLog::Open(options_.out, "eval", options_.resume, ResumeStep()));
    eval_log_ = std::make_unique<logging::MetricsLog>(std::move(log));
  }
  return eval_log_.get();
}

std::unique_ptr<Trainer> TrainingRun::MakeTrainer(BatchSource& source, std::int64_t end_step,
                                                  TrainerHooks hooks) {
  auto trainer =
      std::make_unique<Trainer>(*agent_, sampler_, source, *metrics_log_,
                                TrainerOptions{.end_step = end_step,
                                               .log_every = config().log_every(),
                                               .checkpoint_every = config().checkpoint_every(),
                                               .out = options_.out,
                                               .config_text = ToText(config())},
                                std::move(hooks));
  trainer->StartAt(start_step_, start_checkpoint_);
  return trainer;
}

}  // namespace dfc::learner
