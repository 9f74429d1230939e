#include "deploy/train_cmd.h"

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/checkpoint/checkpoint_io.h"
#include "common/log/metrics_log.h"
#include "common/log/progress.h"
#include "common/perf/stats.h"
#include "learner/agent_checkpoint.h"
#include "learner/agent_options.h"
#include "learner/config.h"
#include "learner/presets.h"
#include "replay/datasets/load.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string agent;
  std::string dataset;
  std::string env;
  std::string config_file;
  std::vector<std::string> presets;
  std::vector<std::string> sets;
  long long steps = -1;
  std::string out;
  bool resume = false;
};

int Fail(const std::string& message, int code = 1) {
  std::cerr << "dfc train: " << message << std::endl;
  return code;
}

int Run(const Options& o) {
  namespace fs = std::filesystem;
  learner::RunConfig cfg = learner::DefaultRunConfig();
  const std::string effective_path = (fs::path(o.out) / "config.txt").string();
  if (o.resume) {
    auto loaded = learner::LoadRunConfigFile(effective_path);
    if (!loaded.ok()) return Fail(loaded.status().message() + " (--resume needs the run's config)");
    cfg = *loaded;
  } else {
    if (!o.config_file.empty()) {
      auto loaded = learner::LoadRunConfigFile(o.config_file);
      if (!loaded.ok()) return Fail(loaded.status().message(), 2);
      cfg = *loaded;
    }
    for (const auto& p : o.presets) {
      if (Status s = learner::ApplyPreset(&cfg, p); !s.ok()) return Fail(s.message(), 2);
    }
    if (!o.agent.empty()) cfg.mutable_agent()->set_agent(o.agent);
    if (!o.dataset.empty()) cfg.set_dataset(o.dataset);
    if (!o.env.empty()) cfg.set_env(o.env);
  }
  if (o.steps >= 0) cfg.set_steps(o.steps);
  for (const auto& a : o.sets) {
    if (Status s = learner::ApplyOverride(&cfg, a); !s.ok()) return Fail(s.message(), 2);
  }
  if (Status s = learner::Validate(cfg); !s.ok()) return Fail(s.message(), 2);
  if (cfg.dataset().empty()) return Fail("no dataset: pass --dataset FILE", 2);
  if (cfg.threads() > 0) omp_set_num_threads(cfg.threads());

  std::fprintf(stderr, "loading %s ...\n", cfg.dataset().c_str());
  auto data = replay::LoadDataset(cfg.dataset(), cfg.env());
  if (!data.ok()) return Fail(data.status().message());
  replay::ReplayTable table({.obs_dim = data->obs_dim,
                             .action_dim = data->action_dim,
                             .capacity = std::max<std::int64_t>(1, data->size())});
  if (Status s = table.LoadOffline(*data); !s.ok()) return Fail(s.message());
  const learner::AgentOptions options =
      learner::AgentOptionsFromConfig(cfg, data->obs_dim, data->action_dim);
  auto made = learner::MakeAgent(options);
  if (!made.ok()) return Fail(made.status().message(), 2);
  learner::Agent& agent = **made;
  Rng sampler(static_cast<std::uint64_t>(cfg.seed()) + 7919);

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return Fail("cannot create " + o.out + ": " + ec.message());
  const std::string config_text = learner::ToText(cfg);
  std::int64_t step = 0;
  if (o.resume) {
    auto ckpt = checkpoint::ReadCheckpoint(o.out);
    if (!ckpt.ok()) return Fail(ckpt.status().message());
    if (Status s = learner::RestoreCheckpoint(*ckpt, agent, sampler); !s.ok())
      return Fail(s.message());
    step = ckpt->step();
    std::fprintf(stderr, "resuming %s at step %lld\n", o.out.c_str(), static_cast<long long>(step));
  } else if (Status s = learner::WriteRunConfigFile(cfg, effective_path); !s.ok()) {
    return Fail(s.message());
  }
  auto log = logging::MetricsLog::Open(
      o.out, "metrics", o.resume, o.resume ? std::optional<std::int64_t>(step + 1) : std::nullopt);
  if (!log.ok()) return Fail(log.status().message());

  replay::Batch batch = table.MakeBatch(options.batch_size);
  learner::StepMetrics metrics;
  metrics.reserve(16);
  std::vector<std::pair<std::string, double>> row;
  logging::Progress progress(std::string("train ") + agent.name(), cfg.steps());
  progress.set_start(step);
  std::string last_checkpoint = "none";
  perf::Stopwatch window;
  std::int64_t window_start = step;
  while (step < cfg.steps()) {
    table.Sample(sampler, batch);
    if (Status s = agent.TrainStep(batch, metrics); !s.ok()) {
      return Fail("step " + std::to_string(step + 1) + ": " + s.message() +
                  ". Stopped; the last good checkpoint is " + last_checkpoint);
    }
    ++step;
    const bool log_now = cfg.log_every() > 0 && step % cfg.log_every() == 0;
    if (log_now || step == cfg.steps()) {
      row.clear();
      for (const auto& [name, value] : metrics) row.emplace_back(name, value);
      row.emplace_back("steps_per_s", (step - window_start) / std::max(1e-9, window.Seconds()));
      window = perf::Stopwatch();
      window_start = step;
      if (Status s = log->Log(step, row); !s.ok()) return Fail(s.message());
    }
    if ((cfg.checkpoint_every() > 0 && step % cfg.checkpoint_every() == 0) || step == cfg.steps()) {
      const Status s = checkpoint::WriteCheckpoint(
          learner::MakeCheckpoint(agent, sampler, config_text, step), o.out);
      if (!s.ok()) return Fail(s.message());
      last_checkpoint = checkpoint::CheckpointPath(o.out, step);
    }
    progress.Update(step, row);
  }
  progress.Finish();
  std::fprintf(stderr, "done: %lld steps; metrics in %s, checkpoint %s\n",
               static_cast<long long>(step), log->csv_path().c_str(), last_checkpoint.c_str());
  return 0;
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Offline training of an agent (fql, dfc; ablations fc, dc) on a dataset, single process");
  cmd->add_option("--agent", o->agent, "fql, dfc, fc or dc (default: the config's, dfc)");
  cmd->add_option("--dataset", o->dataset, "Dataset file (any format `dfc dataset info` reads)");
  cmd->add_option("--env", o->env, "Env name: checks dims, relabels OGBench rewards");
  cmd->add_option("--config", o->config_file, "A RunConfig text file to start from");
  cmd->add_option("--preset", o->presets,
                  "Presets applied in order, e.g. ogbench/antmaze-large-"
                  "navigate, cpu-small");
  cmd->add_option("--steps", o->steps, "Gradient steps (default: the config's)");
  cmd->add_option("--set", o->sets, "Override any config field: field=value (repeatable)");
  cmd->add_option("--out", o->out, "Run directory: config.txt, metrics.csv/.jsonl, checkpoints/")
      ->required();
  cmd->add_flag("--resume", o->resume,
                "Continue the run in --out exactly from its last checkpoint");
  cmd->callback([o] { throw CLI::RuntimeError(Run(*o)); });
}

}  // namespace dfc::deploy
