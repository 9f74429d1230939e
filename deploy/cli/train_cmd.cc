#include "deploy/cli/train_cmd.h"

#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "common/cpu_cores.h"
#include "common/log/progress.h"
#include "common/nn/matmul_precision.h"
#include "common/tasks/goal_conditioned.h"
#include "deploy/cli/command.h"
#include "deploy/cli/config_flags.h"
#include "learner/agents/agent_registry.h"
#include "learner/config.h"
#include "learner/o2o.h"
#include "learner/presets.h"
#include "learner/trainer/run_seeds.h"
#include "learner/trainer/table_batch_source.h"
#include "learner/trainer/train_eval.h"
#include "learner/trainer/training_run.h"
#include "replay/datasets/load.h"
#include "replay/table.h"

namespace dfc::deploy {
namespace {

struct Options {
  ConfigFlags config;
  long long steps = -1;
  std::string out;
  bool resume = false;
};

constexpr char kCommand[] = "train";

int Run(const Options& o) {
  const std::string effective_path = learner::TrainingRun::ConfigPath(o.out);
  DFC_ASSIGN_OR_FAIL(learner::RunConfig cfg,
                     BuildRunConfig(o.config, o.resume ? effective_path : ""), kCommand,
                     o.resume ? 1 : 2);
  if (o.steps >= 0) cfg.set_steps(o.steps);
  if (cfg.dataset().empty()) return Fail(kCommand, "no dataset: pass --dataset FILE", 2);
  // config.txt and the checkpoints record the values, not "-1 = the agent's default": an
  // offline run's plan is its steps, no online phase (idempotent, so --resume reads it back as is).
  cfg = learner::ResolvedRunConfig(cfg, learner::O2oPlan{.offline_steps = cfg.steps()});
  // The run's env is what it evaluates in, now and in `dfc eval` later.
  if (Status gc = tasks::RefuseGoalConditioned(cfg.env(), kCommand); !gc.ok()) {
    return Fail(kCommand, gc.message(), 2);
  }
  // One process, no actors beside it: every usable core unless the config or OMP_NUM_THREADS
  // says otherwise (common/cpu_cores.h).
  const ThreadChoice threads =
      ChooseLearnerThreads(cfg.threads(), std::getenv("OMP_NUM_THREADS"), UsableCores(), {});
  omp_set_num_threads(threads.threads);
  std::fprintf(stderr, "train: %s\n", threads.reason.c_str());

  std::fprintf(stderr, "loading %s ...\n", cfg.dataset().c_str());
  DFC_ASSIGN_OR_FAIL(const auto data, replay::LoadDataset(cfg.dataset(), cfg.env()), kCommand, 1);
  replay::ReplayTable table({.obs_dim = data.obs_dim,
                             .action_dim = data.action_dim,
                             .capacity = std::max<std::int64_t>(1, data.size())});
  if (Status s = table.LoadOffline(data); !s.ok()) return Fail(kCommand, s.message());
  learner::SetupFault fault = learner::SetupFault::kNone;
  auto made = learner::TrainingRun::Make({.config = cfg,
                                          .obs_dim = data.obs_dim,
                                          .action_dim = data.action_dim,
                                          .out = o.out,
                                          .resume = o.resume,
                                          .sampler_seed = learner::TableSamplerSeed(cfg.seed())},
                                         &fault);
  // An agent the config cannot make is a usage error; a run directory or checkpoint, the world's.
  if (!made.ok()) {
    return Fail(kCommand, made.status().message(), fault == learner::SetupFault::kConfig ? 2 : 1);
  }
  learner::TrainingRun& run = **made;
  learner::Agent& agent = run.agent();
  std::fprintf(stderr, "train: matmul %s\n",
               nn::DescribePrecision(agent.options().matmul_precision).c_str());
  for (const std::string& notice : run.notices())
    std::fprintf(stderr, "train: %s\n", notice.c_str());
  if (o.resume) {
    std::fprintf(stderr, "resuming %s at step %lld\n", o.out.c_str(),
                 static_cast<long long>(run.start_step()));
  }
  DFC_ASSIGN_OR_FAIL(const auto eval, learner::TrainEval::Make(run), kCommand, 2);

  logging::Progress progress(std::string("train ") + agent.name(), cfg.steps());
  progress.set_start(run.start_step());
  learner::TableBatchSource source(table, run.sampler());
  learner::TrainerHooks hooks;
  hooks.after_step = [&](std::int64_t at, const learner::MetricsRow& row) -> Status {
    if (eval->Due(at, cfg.steps())) {
      DFC_ASSIGN_OR_RETURN(auto line, eval->Run(at));
      progress.Note(line);
    }
    progress.Update(at, row);
    return Status::Ok();
  };
  const std::unique_ptr<learner::Trainer> trainer =
      run.MakeTrainer(source, cfg.steps(), std::move(hooks));
  if (Status s = trainer->Run(); !s.ok()) return Fail(kCommand, s.message());
  progress.Finish();
  std::fprintf(stderr, "done: %lld steps; metrics in %s, checkpoint %s\n",
               static_cast<long long>(trainer->step()), run.metrics_log().csv_path().c_str(),
               trainer->last_checkpoint().c_str());
  return 0;
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("train", "Offline training of an agent (" + learner::AgentNames() +
                                      ") on a dataset, single process");
  AddConfigFlags(*cmd, o->config);
  cmd->add_option("--steps", o->steps, "Gradient steps (default: the config's)");
  cmd->add_option("--out", o->out, "Run directory: config.txt, metrics.csv/.jsonl, checkpoints/")
      ->required();
  cmd->add_flag("--resume", o->resume,
                "Continue the run in --out exactly from its last checkpoint");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
