#include "deploy/cli/role_cmds.h"

#include <omp.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "actor/actor_process.h"
#include "common/cpu_cores.h"
#include "common/tasks/goal_conditioned.h"
#include "common/tasks/task_registry.h"
#include "deploy/cli/command.h"
#include "deploy/cli/config_flags.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/launcher/stop_signal.h"
#include "learner/agent_options.h"
#include "learner/learner_process.h"
#include "learner/o2o.h"
#include "replay/datasets/load.h"
#include "replay/replay_process.h"
#include "replay/snapshot.h"

namespace dfc::deploy {
namespace {

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "?";
  return buf;
}

// --- dfc replay --------------------------------------------------------------------------------

struct ReplayFlags {
  DdsFlags dds;
  std::string dataset;
  std::string env;
  std::int64_t capacity = 1'000'000;
  std::int64_t online_rows = 0;
  int batch_size = 256;
  double error_steps = 16;
  std::int64_t min_size = 1;
  std::string snapshot;
  double snapshot_every_s = 0;
  std::string wal;  // empty: no write-ahead log
  double wal_sync_ms = replay::WalOptions{}.sync_every_ms;
  int wal_sync_records = replay::WalOptions{}.sync_every_records;
  double wal_segment_mb = static_cast<double>(replay::WalOptions{}.segment_bytes) / (1 << 20);
  std::uint32_t id = 0;
  std::uint64_t seed = 0;
};

int RunReplay(const ReplayFlags& f) {
  omp_set_num_threads(1);
  const std::atomic<bool>& stop = InstallStopSignals();
  int obs_dim = 0, action_dim = 0;
  std::optional<replay::Dataset> data;
  const bool restore = !f.snapshot.empty() && std::filesystem::exists(f.snapshot);
  if (!f.dataset.empty() && !restore) {
    DFC_ASSIGN_OR_FAIL(data, replay::LoadDataset(f.dataset, f.env), "replay", 1);
    obs_dim = data->obs_dim;
    action_dim = data->action_dim;
  } else if (!f.env.empty()) {
    DFC_ASSIGN_OR_FAIL(const tasks::TaskInfo task, tasks::FindTask(f.env), "replay", 2);
    obs_dim = task.obs_dim;
    action_dim = task.action_dim;
  } else {
    return Fail("replay", "give --dataset FILE (the offline data) or --env NAME (its dims)", 2);
  }
  DFC_ASSIGN_OR_FAIL(const auto bus, MakeBus(f.dds, "replay", f.id), "replay", 1);
  replay::ReplayProcessOptions o;
  o.id = f.id;
  o.obs_dim = obs_dim;
  o.action_dim = action_dim;
  // Room for the offline data and every online transition the run will collect, so that online
  // rows never evict offline ones (FQL's buffer: max(2M, N + 1) rows for N + 1M online); a
  // restarted replay keeps the capacity its snapshot was written with.
  std::int64_t needed = (data ? data->size() : 0) + f.online_rows;
  if (restore) {
    DFC_ASSIGN_OR_FAIL(const auto header, replay::ReadSnapshotHeader(f.snapshot), "replay", 1);
    needed =
        std::max<std::int64_t>(needed, std::max<std::int64_t>(header.capacity(), header.rows()));
  }
  o.capacity = std::max<std::int64_t>(f.capacity, needed);
  o.samples_per_insert = f.batch_size;
  o.error_buffer = f.batch_size * f.error_steps;
  o.min_size = f.min_size;
  o.snapshot_path = f.snapshot;
  o.snapshot_every_s = f.snapshot_every_s;
  o.wal.dir = f.wal;
  o.wal.sync_every_ms = f.wal_sync_ms;
  o.wal.sync_every_records = f.wal_sync_records;
  o.wal.segment_bytes = static_cast<std::int64_t>(f.wal_segment_mb * (1 << 20));
  o.seed = f.seed;
  o.host = HostName();
  o.pid = getpid();
  DFC_ASSIGN_OR_FAIL(const auto server, replay::ReplayProcess::Make(o, *bus), "replay", 2);
  // The offline rows first (a snapshot holds them already), then the snapshot, then the log
  // after it: what a replay killed before its first snapshot still has.
  if (!restore && data) {
    if (Status s = server->LoadOffline(*data); !s.ok()) return Fail("replay", s.message());
    std::fprintf(stderr, "replay: %lld offline transitions from %s\n",
                 static_cast<long long>(data->size()), f.dataset.c_str());
  }
  auto restored = server->Restore();
  if (!restored.ok()) return Fail("replay", restored.status().message());
  if (restore) {
    std::fprintf(stderr, "replay: restored %lld rows from %s\n",
                 static_cast<long long>(server->table().size()), f.snapshot.c_str());
  }
  data.reset();
  std::fprintf(stderr, "replay: capacity %lld rows (offline + online)\n",
               static_cast<long long>(o.capacity));
  if (Status s = server->Run(stop); !s.ok()) return Fail("replay", s.message());
  return 0;
}

// --- dfc actor ---------------------------------------------------------------------------------

struct ActorFlags {
  DdsFlags dds;
  actor::ActorProcessOptions options;
};

int RunActor(ActorFlags f) {
  omp_set_num_threads(1);  // one core per actor; inference is one row at a time
  // Its episodes and evaluations run under this name (common/tasks/goal_conditioned.h).
  if (Status gc = tasks::RefuseGoalConditioned(f.options.env, "actor"); !gc.ok()) {
    return Fail("actor", gc.message(), 2);
  }
  const std::atomic<bool>& stop = InstallStopSignals();
  DFC_ASSIGN_OR_FAIL(const auto bus, MakeBus(f.dds, "actor", f.options.id, f.options.incarnation),
                     "actor", 1);
  f.options.host = HostName();
  f.options.pid = getpid();
  DFC_ASSIGN_OR_FAIL(const auto a, actor::ActorProcess::Make(f.options, *bus), "actor", 2);
  if (Status s = a->Run(stop); !s.ok()) return Fail("actor", s.message());
  return 0;
}

// --- dfc learner -------------------------------------------------------------------------------

struct LearnerFlags {
  DdsFlags dds;
  ConfigFlags config;
  std::int64_t offline_steps = -1;  // < 0: the config's o2o_offline_steps
  std::int64_t online_steps = -1;   // < 0: the config's online_steps
  int prefetch = 4;
  std::int64_t publish_every = 100;
  std::string out;
  bool resume = false;
  std::string init_from;  // a checkpoint to start from instead of fresh networks
  // The other roles `dfc launch` started on this host: they pick the learner's OpenMP threads
  // when the config's `threads` is 0 (common/cpu_cores.h).
  HostRoles host;
};

int RunLearner(const LearnerFlags& f) {
  const std::atomic<bool>& stop = InstallStopSignals();
  namespace fs = std::filesystem;
  DFC_ASSIGN_OR_FAIL(
      const learner::RunConfig cfg,
      BuildRunConfig(f.config, f.resume ? (fs::path(f.out) / "config.txt").string() : ""),
      "learner", 2);
  if (cfg.env().empty()) return Fail("learner", "give --env NAME (the task's dims)", 2);
  // The run's evaluations are reported under its env (common/tasks/goal_conditioned.h).
  if (Status gc = tasks::RefuseGoalConditioned(cfg.env(), "learner"); !gc.ok()) {
    return Fail("learner", gc.message(), 2);
  }
  DFC_ASSIGN_OR_FAIL(const tasks::TaskInfo task, tasks::FindTask(cfg.env()), "learner", 2);
  const ThreadChoice threads =
      ChooseLearnerThreads(cfg.threads(), std::getenv("OMP_NUM_THREADS"), UsableCores(), f.host);
  omp_set_num_threads(threads.threads);
  std::fprintf(stderr, "learner: %s\n", threads.reason.c_str());
  DFC_ASSIGN_OR_FAIL(const auto bus, MakeBus(f.dds, "learner"), "learner", 1);
  // An offline-to-online run: FQL's one alpha for both phases (learner/o2o.h).
  const learner::O2oPlan plan = learner::PlanO2o(cfg, f.offline_steps, f.online_steps);
  learner::LearnerProcessOptions o;
  o.config = learner::LearnerRunConfig(cfg, plan);
  o.obs_dim = task.obs_dim;
  o.action_dim = task.action_dim;
  o.offline_steps = plan.offline_steps;
  o.online_steps = plan.online_steps;
  o.prefetch = f.prefetch;
  o.publish_every = f.publish_every;
  o.out = f.out;
  o.resume = f.resume && fs::exists(fs::path(f.out) / "checkpoints");
  o.init_from = f.init_from;
  o.host = HostName();
  o.pid = getpid();
  DFC_ASSIGN_OR_FAIL(const auto l, learner::LearnerProcess::Make(o, *bus), "learner", 2);
  std::fprintf(
      stderr, "learner: %s on %s, %s%s\n", cfg.agent().agent().c_str(), cfg.env().c_str(),
      plan.Describe().c_str(),
      o.resume ? ", resumed" : (o.init_from.empty() ? "" : (", from " + o.init_from).c_str()));
  std::fprintf(stderr, "learner: publishes exploration noise std %g (%s) with its weights\n",
               learner::ExplorationNoise(o.config.agent()),
               learner::ExplorationNoiseSource(cfg.agent()).c_str());
  if (Status s = l->Run(stop); !s.ok()) return Fail("learner", s.message());
  return 0;
}

}  // namespace

void AddRoleCommands(CLI::App& app) {
  auto r = std::make_shared<ReplayFlags>();
  CLI::App* replay_cmd = app.add_subcommand(
      "replay",
      "The replay server of a distributed run (offline data + online ring, rate limiter)");
  AddDdsFlags(*replay_cmd, r->dds);
  replay_cmd->add_option("--dataset", r->dataset, "Offline dataset (any format dfc reads)");
  replay_cmd->add_option("--env", r->env, "Env: checks / relabels the dataset, gives the dims");
  replay_cmd->add_option("--capacity", r->capacity, "Rows, offline + online (at least)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  replay_cmd
      ->add_option("--online-rows", r->online_rows,
                   "Online transitions to make room for beside the offline data (dfc launch: the "
                   "run's online steps)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  replay_cmd
      ->add_option("--batch-size", r->batch_size,
                   "The learner's batch size: samples per insert online (UTD 1)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  replay_cmd
      ->add_option("--error-steps", r->error_steps,
                   "Rate limiter slack, in learner steps either way")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  replay_cmd
      ->add_option("--min-size", r->min_size,
                   "Online transitions held before the first online sample (the run's "
                   "online_warmup; OGBench's seed_steps)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  replay_cmd->add_option("--snapshot", r->snapshot,
                         "Snapshot file: written on stop (and periodically); restored at start "
                         "when it exists");
  replay_cmd->add_option("--snapshot-every", r->snapshot_every_s, "Seconds between snapshots")
      ->capture_default_str();
  replay_cmd->add_option("--wal", r->wal,
                         "Write-ahead log directory: every online batch is logged (and group-"
                         "fsynced) before it is sampleable, and replayed after the snapshot at "
                         "start, so that with the actors' re-sends a kill -9 loses nothing; none "
                         "by default (dfc launch passes "
                         "RUN/replay.wal)");
  replay_cmd
      ->add_option("--wal-sync-ms", r->wal_sync_ms,
                   "Group fsync: the longest a logged batch waits for its fsync (and its ack)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  replay_cmd
      ->add_option("--wal-sync-records", r->wal_sync_records,
                   "Group fsync: ... or this many logged batches, whichever comes first (0: no "
                   "count rule)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  replay_cmd
      ->add_option("--wal-segment-mb", r->wal_segment_mb,
                   "Log segment size: a new segment starts past it (and at each snapshot, which "
                   "deletes the segments it covers)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  replay_cmd->add_option("--id", r->id, "Replay id")->capture_default_str();
  replay_cmd->add_option("--seed", r->seed, "Sampling seed")->capture_default_str();
  OnRun(replay_cmd, [r] { return RunReplay(*r); });

  auto a = std::make_shared<ActorFlags>();
  CLI::App* actor_cmd = app.add_subcommand(
      "actor", "One actor of a distributed run: env rollouts with the learner's newest policy");
  AddDdsFlags(*actor_cmd, a->dds);
  actor_cmd->add_option("--env", a->options.env, "Task to act in: one dfc simulates (`dfc tasks`)")
      ->required();
  actor_cmd->add_option("--id", a->options.id, "Actor id (unique in the run)")
      ->capture_default_str();
  actor_cmd
      ->add_option("--incarnation", a->options.incarnation, "Restart count (the launcher bumps it)")
      ->capture_default_str();
  actor_cmd->add_option("--noise", a->options.exploration_noise,
                        "Exploration noise std added to actions while collecting, never in "
                        "evaluations. Default: the value the learner's weights carry (its "
                        "agent's: 0 for fql and sac, 0.3 for dfc, fc and dc, or the config's "
                        "agent.exploration_noise); given, it wins. The log says which is used");
  actor_cmd
      ->add_option("--matmul-precision", a->options.matmul_precision,
                   "Precision of the policy forward's products, evaluations included: fp32 or "
                   "bf16_inference (bf16 inputs, float32 sums; only where the kernel set has bf16 "
                   "dot products, else fp32 runs and the log says so). Default: what the "
                   "learner's weights carry (the run's agent.matmul_precision); given, it wins. "
                   "The log says which is used")
      ->check(CLI::IsMember({"fp32", "bf16_inference"}));
  actor_cmd->add_option("--batch-rows", a->options.batch_rows, "Transitions per message")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  actor_cmd
      ->add_option("--stale-after", a->options.stale_after_s,
                   "Seconds without the learner before pausing on stale weights")
      ->capture_default_str();
  actor_cmd
      ->add_option("--resend-buffer", a->options.resend_buffer,
                   "Sent batches kept until the replay acknowledges them as durable, re-sent "
                   "when it restarts; when full, the actor stops collecting (state backlog) "
                   "until acks free room, so nothing is dropped")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  actor_cmd
      ->add_option("--resend-after", a->options.resend_after_s,
                   "Seconds a kept batch may stay unacknowledged while later ones are acked "
                   "before it is re-sent (lost in flight)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  actor_cmd->add_option("--sent-log", a->options.sent_log,
                        "Append one line per batch first sent to this file: \"actor incarnation "
                        "seq rows episode_done\" (flushed per line; dfc launch gives each actor "
                        "RUN/actors/actor-ID.sent)");
  actor_cmd->add_option("--seed", a->options.seed, "Seed")->capture_default_str();
  OnRun(actor_cmd, [a] { return RunActor(*a); });

  auto l = std::make_shared<LearnerFlags>();
  CLI::App* learner_cmd = app.add_subcommand(
      "learner", "The learner of a distributed run: offline then online training over DDS");
  AddDdsFlags(*learner_cmd, l->dds);
  AddConfigFlags(*learner_cmd, l->config);
  learner_cmd->add_option("--offline-steps", l->offline_steps,
                          "Gradient steps on offline data (default: the config's "
                          "o2o_offline_steps)");
  learner_cmd->add_option("--online-steps", l->online_steps,
                          "Gradient steps online, one per collected transition (default: the "
                          "config's online_steps)");
  learner_cmd->add_option("--prefetch", l->prefetch, "Sample batches kept in flight (1..8)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  learner_cmd->add_option("--publish-every", l->publish_every, "Steps between weight publications")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  learner_cmd->add_option("--out", l->out, "Run directory")->required();
  learner_cmd->add_flag("--resume", l->resume, "Continue from the run directory's checkpoint");
  learner_cmd->add_option("--init-from", l->init_from,
                          "Start from this checkpoint (file or run directory, e.g. a `dfc train` "
                          "run) instead of fresh networks; its step counts as offline steps done. "
                          "--resume wins once the run has checkpoints of its own");
  learner_cmd
      ->add_option("--actors-on-host", l->host.actors,
                   "Actor processes sharing this host's cores (dfc launch passes it); with "
                   "threads = 0 they pick the OpenMP threads (docs/running.md, Threads)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  learner_cmd->add_flag("--replay-on-host", l->host.replay,
                        "The replay shares this host's cores (dfc launch passes it)");
  OnRun(learner_cmd, [l] { return RunLearner(*l); });
}

}  // namespace dfc::deploy
