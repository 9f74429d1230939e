// The learner case: gradient steps/s of the same agent and config, (a) in process over a replay
// table (`dfc train`'s Trainer) and (b) learner::LearnerProcess fed by a `dfc replay` process over
// loopback DDS, in interleaved rounds (bench_dds.h).
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/log/csv_table.h"
#include "common/log/metrics_log.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "deploy/bench/dds_cases.h"
#include "deploy/cli/command.h"
#include "deploy/launcher/stop_signal.h"
#include "learner/agent_options.h"
#include "learner/learner_process.h"
#include "learner/trainer/run_seeds.h"
#include "learner/trainer/table_batch_source.h"
#include "learner/trainer/trainer.h"
#include "replay/snapshot.h"
#include "replay/table.h"

namespace dfc::deploy::bench_dds {
namespace {

// Random transitions of the learner case's dims: the step's cost does not depend on the values.
replay::Dataset RandomDataset(const Options& o) {
  replay::Dataset d;
  d.source = "dfc bench dds";
  d.format = "snapshot";
  d.obs_dim = o.obs_dim;
  d.action_dim = o.action_dim;
  const std::size_t n = static_cast<std::size_t>(o.replay_rows);
  Rng rng(11);
  d.observations.resize(n * o.obs_dim);
  d.next_observations.resize(n * o.obs_dim);
  d.actions.resize(n * o.action_dim);
  for (float& v : d.observations) v = static_cast<float>(rng.Normal());
  for (float& v : d.next_observations) v = static_cast<float>(rng.Normal());
  for (float& v : d.actions) v = static_cast<float>(rng.Uniform(-1, 1));
  d.rewards.assign(n, -1.0f);
  d.masks.assign(n, 1.0f);
  d.terminals.assign(n, 0.0f);
  for (std::size_t i = 999; i < n; i += 1000) d.terminals[i] = 1.0f;  // 1000-step episodes
  d.ClipActions();
  return d;
}

// The `dfc train` loop: a learner::Trainer over a TableBatchSource (table.Sample +
// agent.TrainStep in this thread, logging every o.warmup_steps into a run directory `out`); the
// seconds from the end of step o.warmup_steps to the end of the last, `steps` later, so neither
// the warm-up nor the final checkpoint is timed.
StatusOr<double> LocalSeconds(const Options& o, const learner::RunConfig& config,
                              const replay::ReplayTable& table, const std::string& out,
                              std::int64_t steps) {
  const learner::AgentOptions options =
      learner::AgentOptionsFromConfig(config, o.obs_dim, o.action_dim);
  DFC_ASSIGN_OR_RETURN(auto agent, learner::MakeAgent(options));
  Rng sampler(learner::TableSamplerSeed(config.seed()));
  learner::TableBatchSource source(table, sampler);
  DFC_ASSIGN_OR_RETURN(auto log, logging::MetricsLog::Open(out, "metrics", false, std::nullopt));
  const std::int64_t end = o.warmup_steps + steps;
  perf::Stopwatch sw;
  double seconds = 0;
  learner::TrainerHooks hooks;
  hooks.after_step = [&](std::int64_t step, const learner::MetricsRow&) {
    if (step == o.warmup_steps) sw = perf::Stopwatch();
    if (step == end) seconds = sw.Seconds();
    return Status::Ok();
  };
  learner::Trainer trainer(*agent, sampler, source, log,
                           {.end_step = end,
                            .log_every = o.warmup_steps,
                            .checkpoint_every = 0,
                            .out = out,
                            .config_text = learner::ToText(config)},
                           std::move(hooks));
  DFC_RETURN_IF_ERROR(trainer.Run());
  return seconds;
}

// learner::LearnerProcess itself (credits with prefetch, weight publication every 100 steps,
// status, metrics log) fed by the replay process: o.warmup_steps + `steps` offline steps into a
// run directory `out`; the seconds from its metrics.csv between the rows at the warm-up's end and
// the last step (log_every = warm-up, so the final checkpoint is not timed).
StatusOr<double> RemoteSeconds(const Options& o, learner::RunConfig config, transport::Bus& bus,
                               const std::string& out, std::uint32_t id, std::int64_t steps) {
  config.set_log_every(o.warmup_steps);
  config.set_checkpoint_every(0);
  config.set_eval_every(0);
  learner::LearnerProcessOptions lo;
  lo.config = config;
  lo.obs_dim = o.obs_dim;
  lo.action_dim = o.action_dim;
  lo.offline_steps = o.warmup_steps + steps;
  lo.prefetch = o.prefetch;
  lo.out = out;
  lo.id = id;
  lo.pid = getpid();
  lo.progress = false;
  DFC_ASSIGN_OR_RETURN(auto l, learner::LearnerProcess::Make(lo, bus));
  // The replay knows this participant already (WaitForReplay); its reader meets the learner's
  // new request writer within milliseconds. A request sent before that is lost and re-sent
  // after 2 s: harmless (warm-up), only slower.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  DFC_RETURN_IF_ERROR(l->Run(InstallStopSignals()));
  if (InstallStopSignals().load()) return Status::Error("interrupted");
  DFC_ASSIGN_OR_RETURN(auto csv, logging::ReadCsvTable(out + "/metrics.csv"));
  DFC_ASSIGN_OR_RETURN(auto step, csv.Require("step"));
  DFC_ASSIGN_OR_RETURN(auto wall, csv.Require("wall_s"));
  const std::vector<double>& s = *step;
  const std::vector<double>& w = *wall;
  for (std::size_t r = 0; r < s.size(); ++r) {
    if (s[r] != static_cast<double>(o.warmup_steps)) continue;
    return std::max(1e-3, w.back() - w[r]);  // wall_s is rounded to milliseconds
  }
  return Status::Error(out + "/metrics.csv has no row at the end of the warm-up, step " +
                       std::to_string(o.warmup_steps));
}

// Until the replay process says "running" on `status` (it has loaded its data and serves).
Status WaitForReplay(transport::Subscriber<transport::ProcessStatus>& status, Supervisor& sup,
                     const std::string& log_dir, const std::string& name) {
  std::vector<transport::ProcessStatus> got;
  const auto start = std::chrono::steady_clock::now();
  while (Seconds(std::chrono::steady_clock::now() - start) < 60) {
    if (InstallStopSignals().load()) return Status::Error("interrupted");
    const std::string dead = DeadChild(sup, log_dir);
    if (!dead.empty()) return Status::Error(dead);
    status.Wait(std::chrono::milliseconds(50));
    got.clear();
    status.Take(got, 64);
    for (const auto& s : got) {
      if (s.role == "replay" && s.state == "running") return Status::Ok();
    }
  }
  return Status::Error("the replay process did not report running within 60 s; see " + log_dir +
                       "/" + name + ".log");
}

}  // namespace

StatusOr<std::vector<nlohmann::json>> LearnerCase(const Options& o) {
  DFC_ASSIGN_OR_RETURN(auto config, BenchConfig(o));
  const learner::AgentOptions agent =
      learner::AgentOptionsFromConfig(config, o.obs_dim, o.action_dim);
  // Whole multiples of the warm-up, the metrics log's interval (RemoteSeconds).
  const std::int64_t steps =
      (o.learner_steps + o.warmup_steps - 1) / o.warmup_steps * o.warmup_steps;
  DFC_ASSIGN_OR_RETURN(auto scratch, ScratchDir::Make());
  const std::string dir = scratch->path();
  const std::string data_path = dir + "/bench.dfcsnap";
  replay::ReplayTable table({.obs_dim = o.obs_dim,
                             .action_dim = o.action_dim,
                             .capacity = std::max<std::int64_t>(1, o.replay_rows)});
  {
    const replay::Dataset data = RandomDataset(o);
    DFC_RETURN_IF_ERROR(table.LoadOffline(data));
    DFC_RETURN_IF_ERROR(replay::WriteDatasetSnapshot(data, data_path));
  }
  std::filesystem::create_directories(dir + "/logs");
  Supervisor sup(SelfExe(), dir + "/logs");
  // One replay process per transport: plain, and with --security a secured one (its own tag),
  // each serving the learner this process runs with a bus of the same kind.
  struct Remote {
    const char* name;
    std::unique_ptr<dds::DdsBus> bus;
  };
  std::vector<Remote> remotes;
  for (const bool secured : {false, true}) {
    if (secured && !o.security) break;
    DdsFlags dds = RoleDds(o, secured ? "learner-secured" : "learner");
    if (secured) dds.security = o.security_dir;
    DFC_ASSIGN_OR_RETURN(auto bus, MakeBus(dds, secured ? "learner" : "bench"));
    DFC_ASSIGN_OR_RETURN(auto status, bus->MakeSubscriber<transport::ProcessStatus>());
    const std::string name = secured ? "replay-secured" : "replay";
    DFC_RETURN_IF_ERROR(sup.Start(
        Child(name,
              {"replay", "--dataset", data_path, "--capacity", std::to_string(o.replay_rows),
               "--batch-size", std::to_string(agent.batch_size), "--seed", "1"},
              dds)));
    DFC_RETURN_IF_ERROR(WaitForReplay(*status, sup, dir + "/logs", name));
    remotes.push_back({secured ? "secured" : "remote", std::move(bus)});
  }

  const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
  std::vector<nlohmann::json> lines;
  std::uint32_t learner_id = 0;  // one per measurement: the replay keeps each one's credits
  int local_runs = 0;            // each in a run directory of its own
  for (const int threads : o.threads) {
    omp_set_num_threads(threads);
    // Rounds in the order local, remote[, secured], [secured,] remote, local, ...: load that
    // drifts during the run (this VM's host, other builds) then weighs on all about equally.
    const int variants = 1 + static_cast<int>(remotes.size());
    std::vector<double> seconds(variants, 0.0);
    for (int round = 0; round < o.rounds; ++round) {
      for (int k = 0; k < variants; ++k) {
        const int v = round % 2 == 0 ? k : variants - 1 - k;
        if (v == 0) {
          ++local_runs;
          DFC_ASSIGN_OR_RETURN(
              auto t,
              LocalSeconds(o, config, table, dir + "/local-" + std::to_string(local_runs), steps));
          seconds[0] += t;
        } else {
          ++learner_id;
          DFC_ASSIGN_OR_RETURN(auto t, RemoteSeconds(o, config, *remotes[v - 1].bus,
                                                     dir + "/learner-" + std::to_string(learner_id),
                                                     learner_id, steps));
          seconds[v] += t;
        }
        const std::string dead = DeadChild(sup, dir + "/logs");
        if (!dead.empty()) return Status::Error(dead);
      }
    }
    const double timed = static_cast<double>(steps * o.rounds);
    const double local = timed / seconds[0], remote = timed / seconds[1];
    lines.push_back(nlohmann::json{
        {"case", "learner_remote_replay"},
        {"agent", agent.agent},
        {"preset", config.preset()},
        {"hidden", agent.hidden},
        {"batch_size", agent.batch_size},
        {"obs_dim", o.obs_dim},
        {"action_dim", o.action_dim},
        {"threads", threads},
        {"steps", steps},
        {"rounds", o.rounds},
        {"warmup_steps", o.warmup_steps},
        {"replay_rows", o.replay_rows},
        {"prefetch", o.prefetch},
        {"local_steps_per_s", local},
        {"remote_steps_per_s", remote},
        {"ratio", remote / local},
        {"target_ratio", 0.95},
        {"omp_wait_policy", wait_policy != nullptr ? wait_policy : "unset"},
        {"local", "in-process ReplayTable: table.Sample + agent.TrainStep (dfc train)"},
        {"remote",
         "learner::LearnerProcess in this process; a `dfc replay` process serving it over "
         "loopback UDP"}});
    if (remotes.size() > 1) {
      const double secured = timed / seconds[2];
      lines.back()["secured_steps_per_s"] = secured;
      lines.back()["secured_ratio"] = secured / local;
      lines.back()["secured"] = "the same with DDS Security on both sides (dfc security init)";
    }
  }
  sup.Stop(10.0);
  return lines;
}

}  // namespace dfc::deploy::bench_dds
