#include "deploy/cli/trace_cmd.h"

#include <cstdio>
#include <memory>
#include <string>

#include "deploy/cli/command.h"
#include "deploy/cli/config_flags.h"
#include "learner/step_trace.h"

namespace dfc::deploy {
namespace {

struct TraceFlags {
  ConfigFlags config;
  learner::StepTraceOptions trace;
  std::string out;
};

int Run(const TraceFlags& f) {
  DFC_ASSIGN_OR_FAIL(const learner::RunConfig cfg, BuildRunConfig(f.config), "trace", 2);
  std::string summary;
  if (Status s = learner::WriteStepTrace(cfg, f.trace, f.out, &summary); !s.ok()) {
    std::fprintf(stderr, "dfc trace: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("trace: %s\n", summary.c_str());
  return 0;
}

}  // namespace

void AddTraceCommand(CLI::App& app) {
  auto f = std::make_shared<TraceFlags>();
  CLI::App* cmd = app.add_subcommand(
      "trace",
      "Write one gradient step whole (parameters before and after, batch, random draws, losses, "
      "gradients) for the PyTorch reference, which reads the step's hyperparameters from the same "
      "--config file: /usr/bin/python3 tests/reference/step_reference.py TRACE.npz --config FILE "
      "--proto-dir build/tests/reference/proto (tests/reference/README.md)");
  AddConfigFlags(*cmd, f->config);
  cmd->add_option("--obs-dim", f->trace.obs_dim, "Observation dims of the random batches")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--action-dim", f->trace.action_dim, "Action dims of the random batches")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--warm-steps", f->trace.warm_steps,
                  "Ordinary steps before the traced one (targets then differ from online nets)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--perturb-targets", f->trace.perturb_targets,
                  "Std of noise added to the target networks before the traced step, so that "
                  "they differ clearly from the online ones")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--batch-seed", f->trace.batch_seed, "Seed of the random batches")
      ->capture_default_str();
  cmd->add_flag("--double", f->trace.double_precision,
                "Trace the double-precision agents (the reference then checks in float64)");
  cmd->add_option("--out", f->out, "The trace file (.npz), written atomically")->required();
  OnRun(cmd, [f] { return Run(*f); });
}

}  // namespace dfc::deploy
