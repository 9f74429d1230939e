#include "deploy/cli/train_cmd.h"

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/rollout.h"
#include "common/checkpoint/checkpoint_io.h"
#include "common/cpu_cores.h"
#include "common/log/metrics_log.h"
#include "common/log/progress.h"
#include "common/perf/stats.h"
#include "common/tasks/goal_conditioned.h"
#include "deploy/cli/acting_policy.h"
#include "deploy/cli/command.h"
#include "deploy/cli/config_flags.h"
#include "learner/agent_checkpoint.h"
#include "learner/agent_options.h"
#include "learner/config.h"
#include "learner/o2o.h"
#include "learner/presets.h"
#include "learner/trainer/table_batch_source.h"
#include "learner/trainer/trainer.h"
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

// Evaluation during training when the run's env is one dfc simulates: eval_episodes episodes of
// the current one-step policy every eval_every steps, logged to DIR/eval.{csv,jsonl}. It uses its
// own noise stream, so it never changes the training run (resume stays exact).
class TrainEval {
 public:
  static StatusOr<std::unique_ptr<TrainEval>> Make(const learner::RunConfig& cfg,
                                                   learner::Agent& learner_agent,
                                                   const std::string& out, bool resume,
                                                   std::int64_t step) {
    std::unique_ptr<TrainEval> e(new TrainEval);
    const learner::AgentOptions& agent = learner_agent.options();
    if (cfg.eval_every() <= 0 || cfg.env().empty()) return e;
    auto env = actor::MakeEnv(cfg.env());
    if (!env.ok()) return e;  // not a simulated task (e.g. a D4RL name): nothing to evaluate in
    if ((*env)->spec().obs_dim != agent.obs_dim || (*env)->spec().action_dim != agent.action_dim) {
      return Status::Error("env " + cfg.env() + " does not match the dataset's dims");
    }
    e->env_ = std::move(env).value();
    DFC_ASSIGN_OR_RETURN(e->policy_, MakeActingPolicy(learner_agent));
    e->every_ = cfg.eval_every();
    e->episodes_ = cfg.eval_episodes();
    e->seed_ = static_cast<std::uint64_t>(cfg.seed()) * 1000003ull + 17;
    DFC_ASSIGN_OR_RETURN(
        auto log,
        logging::MetricsLog::Open(out, "eval", resume,
                                  resume ? std::optional<std::int64_t>(step + 1) : std::nullopt));
    e->log_ = std::make_unique<logging::MetricsLog>(std::move(log));
    return e;
  }

  bool Due(std::int64_t step, std::int64_t last) const {
    return env_ && (step % every_ == 0 || step == last);
  }

  // Evaluates the agent's current policy; returns the summary line for the terminal.
  StatusOr<std::string> Run(learner::Agent& agent, std::int64_t step) {
    DFC_RETURN_IF_ERROR(RefreshActingPolicy(agent, *policy_));
    policy_->set_deterministic(true);
    perf::Stopwatch sw;
    const actor::EvalSummary s =
        actor::Evaluate(*env_, *policy_, episodes_, seed_ + static_cast<std::uint64_t>(step));
    DFC_RETURN_IF_ERROR(log_->Log(step, {{"success", s.success},
                                         {"success_std", s.success_std},
                                         {"return_mean", s.mean_return},
                                         {"return_std", s.return_std},
                                         {"length_mean", s.mean_length},
                                         {"episodes", s.episodes},
                                         {"eval_seconds", sw.Seconds()}}));
    char line[160];
    std::snprintf(line, sizeof(line), "eval step %lld: success %.1f +- %.1f, return %.1f (%d eps)",
                  static_cast<long long>(step), s.success, s.success_std, s.mean_return,
                  s.episodes);
    return std::string(line);
  }

 private:
  TrainEval() = default;
  std::unique_ptr<actor::Env> env_;
  std::unique_ptr<actor::LearnedPolicy> policy_;
  std::unique_ptr<logging::MetricsLog> log_;
  std::int64_t every_ = 0;
  int episodes_ = 0;
  std::uint64_t seed_ = 0;
};

int Run(const Options& o) {
  namespace fs = std::filesystem;
  const std::string effective_path = (fs::path(o.out) / "config.txt").string();
  auto built = BuildRunConfig(o.config, o.resume ? effective_path : "");
  if (!built.ok()) return Fail(kCommand, built.status().message(), o.resume ? 1 : 2);
  learner::RunConfig cfg = std::move(built).value();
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
  auto data = replay::LoadDataset(cfg.dataset(), cfg.env());
  if (!data.ok()) return Fail(kCommand, data.status().message());
  replay::ReplayTable table({.obs_dim = data->obs_dim,
                             .action_dim = data->action_dim,
                             .capacity = std::max<std::int64_t>(1, data->size())});
  if (Status s = table.LoadOffline(*data); !s.ok()) return Fail(kCommand, s.message());
  const learner::AgentOptions options =
      learner::AgentOptionsFromConfig(cfg, data->obs_dim, data->action_dim);
  auto made = learner::MakeAgent(options);
  if (!made.ok()) return Fail(kCommand, made.status().message(), 2);
  learner::Agent& agent = **made;
  Rng sampler(static_cast<std::uint64_t>(cfg.seed()) + 7919);

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return Fail(kCommand, "cannot create " + o.out + ": " + ec.message());
  const std::string config_text = learner::ToText(cfg);
  std::int64_t step = 0;
  if (o.resume) {
    auto ckpt = checkpoint::ReadCheckpoint(o.out);
    if (!ckpt.ok()) return Fail(kCommand, ckpt.status().message());
    if (Status s = learner::RestoreCheckpoint(*ckpt, agent, sampler); !s.ok())
      return Fail(kCommand, s.message());
    step = ckpt->step();
    std::fprintf(stderr, "resuming %s at step %lld\n", o.out.c_str(), static_cast<long long>(step));
  } else if (Status s = learner::WriteRunConfigFile(cfg, effective_path); !s.ok()) {
    return Fail(kCommand, s.message());
  }
  auto log = logging::MetricsLog::Open(
      o.out, "metrics", o.resume, o.resume ? std::optional<std::int64_t>(step + 1) : std::nullopt);
  if (!log.ok()) return Fail(kCommand, log.status().message());

  auto eval = TrainEval::Make(cfg, agent, o.out, o.resume, step);
  if (!eval.ok()) return Fail(kCommand, eval.status().message(), 2);

  logging::Progress progress(std::string("train ") + agent.name(), cfg.steps());
  progress.set_start(step);
  learner::TableBatchSource source(table, sampler);
  learner::TrainerHooks hooks;
  hooks.after_step = [&](std::int64_t at, const learner::MetricsRow& row) -> Status {
    if ((*eval)->Due(at, cfg.steps())) {
      DFC_ASSIGN_OR_RETURN(auto line, (*eval)->Run(agent, at));
      progress.Note(line);
    }
    progress.Update(at, row);
    return Status::Ok();
  };
  learner::Trainer trainer(agent, sampler, source, *log,
                           {.end_step = cfg.steps(),
                            .log_every = cfg.log_every(),
                            .checkpoint_every = cfg.checkpoint_every(),
                            .out = o.out,
                            .config_text = config_text},
                           std::move(hooks));
  trainer.StartAt(step, o.resume ? checkpoint::CheckpointPath(o.out, step) : "");
  if (Status s = trainer.Run(); !s.ok()) return Fail(kCommand, s.message());
  progress.Finish();
  std::fprintf(stderr, "done: %lld steps; metrics in %s, checkpoint %s\n",
               static_cast<long long>(trainer.step()), log->csv_path().c_str(),
               trainer.last_checkpoint().c_str());
  return 0;
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Offline training of an agent (fql, dfc; ablations fc, dc) on a dataset, single process");
  AddConfigFlags(*cmd, o->config);
  cmd->add_option("--steps", o->steps, "Gradient steps (default: the config's)");
  cmd->add_option("--out", o->out, "Run directory: config.txt, metrics.csv/.jsonl, checkpoints/")
      ->required();
  cmd->add_flag("--resume", o->resume,
                "Continue the run in --out exactly from its last checkpoint");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
