#include "deploy/bench/bench_dds.h"

#include <memory>
#include <string>

#include "deploy/bench/dds_cases.h"
#include "deploy/bench/fanout_cmd.h"
#include "deploy/cli/command.h"
#include "deploy/cli/security_cmd.h"
#include "learner/agents/agent_registry.h"

namespace dfc::deploy {
namespace {

using bench_dds::Options;
using bench_dds::Wants;

int Fail(const Status& s) { return deploy::Fail("bench dds", s.message()); }

int Run(Options o) {
  if (Wants(o, "learner")) bench_dds::ReexecWithPassiveOpenMp();
  std::unique_ptr<bench_dds::ScratchDir> security_scratch;
  if (o.security) {
    auto scratch = bench_dds::ScratchDir::Make();
    if (!scratch.ok()) return Fail(scratch.status());
    security_scratch = std::move(scratch).value();
    o.security_dir = security_scratch->path() + "/security";
    if (Status s = MakeSecurityDirectory(o.security_dir, 1); !s.ok()) return Fail(s);
  }
  if (Status s = bench_dds::RunTransportCases(o); !s.ok()) return Fail(s);
  if (Wants(o, "learner")) {
    if (Status s = bench_dds::RunLearnerCase(o); !s.ok()) return Fail(s);
  }
  if (Wants(o, "actors")) {
    if (Status s = bench_dds::RunActorsCase(o); !s.ok()) return Fail(s);
  }
  if (Wants(o, "fanout")) {
    if (Status s = bench_dds::RunFanoutCase(o); !s.ok()) return Fail(s);
  }
  return 0;
}

}  // namespace

void AddBenchDdsCommand(CLI::App& bench) {
  auto o = std::make_shared<bench_dds::Options>();
  CLI::App* cmd = bench.add_subcommand(
      "dds",
      "Cyclone DDS: policy latency and batches per second (tuned vs Cyclone's defaults), "
      "learner steps/s with a remote replay process against the in-process table, env steps/s "
      "of 1, 2, 4 actor processes");
  cmd->add_option("--cases", o->cases,
                  "Cases to run, comma-separated: latency, batches, learner, actors, fanout "
                  "(fanout only when named)")
      ->delimiter(',')
      ->check(CLI::IsMember({"latency", "batches", "learner", "actors", "fanout"}))
      ->capture_default_str();
  cmd->add_option("--sends", o->sends, "latency: policy sends per config (after 5 warm-up sends)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "batches: seconds per stream case and config")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  cmd->add_option("--domain", o->domain, "DDS domain id (runs are kept apart by a unique tag)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_option("--agent", o->agent, "learner: agent (" + learner::AgentNames() + ")")
      ->capture_default_str();
  cmd->add_option("--preset", o->presets,
                  "learner / actors: presets applied in order (e.g. paper; see learner/presets.h)")
      ->capture_default_str();
  cmd->add_option("--set", o->sets,
                  "learner / actors: config override field=value, repeatable (e.g. --set "
                  "hidden_dims=512,512 --set batch_size=128)");
  cmd->add_option("--obs-dim", o->obs_dim, "learner: observation width of the random data")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--action-dim", o->action_dim, "learner: action width of the random data")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--threads", o->threads,
                  "learner: OpenMP thread counts, side by side (OMP_WAIT_POLICY=passive unless "
                  "set: the command restarts itself with it, as dfc launch starts the learner)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--learner-steps", o->learner_steps,
                  "learner: timed steps per variant (rounded up to a multiple of the warm-up)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--rounds", o->rounds,
                  "learner: timed runs of each variant, interleaved local, remote, remote, local")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--warmup-steps", o->warmup_steps, "learner: untimed steps before timing")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--replay-rows", o->replay_rows, "learner: rows of random data in the replay")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--prefetch", o->prefetch, "learner: sample batches in flight (1..8)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--env", o->env, "actors: task the actors step")->capture_default_str();
  cmd->add_option("--actor-counts", o->actor_counts, "actors: actor process counts, in turn")
      ->delimiter(',')
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--actor-seconds", o->actor_seconds,
                  "actors: seconds measured per count (and for the bare loop, run before and "
                  "after them)")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  cmd->add_option("--wal-dir", o->wal_dir,
                  "batches: directory for the write-ahead log case (default: a scratch dir under "
                  "/tmp); put it on the disk the replay's run directory will be on");
  cmd->add_option("--wal-sync-ms", o->wal_sync_ms,
                  "batches: the log's group-fsync deadline in ms (default: replay::WalOptions')")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--wal-sync-records", o->wal_sync_records,
                  "batches: ... or fsync after this many batches (0: no count rule)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--wal-buffer-bytes", o->wal_buffer_bytes,
                  "batches: the log's gather buffer (records up to a quarter of it are written "
                  "one write per group; 0: a writev per record)")
      ->capture_default_str();
  cmd->add_flag("--wal-inline-fsync", o->wal_inline_fsync,
                "batches: fdatasync on the reader's thread instead of the log's sync thread");
  cmd->add_option("--fanout-counts", o->fanout_counts,
                  "fanout: reader process counts, in turn (ratios against the first); with --json "
                  "one line per count and variant (write_median_ms, to_last_median_ms, ...)")
      ->delimiter(',')
      ->check(CLI::Range(1, 116))
      ->capture_default_str();
  cmd->add_option("--fanout-rounds", o->fanout_rounds,
                  "fanout: policy versions timed per reader count and variant")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_flag("--security", o->security,
                "latency, batches, learner: each also with DDS Security on (a scratch directory "
                "from `dfc security init`), beside it off, in the same run");
  cmd->add_flag("--json", o->json,
                "One JSON object per line: per case and config for latency / batches "
                "(median_ms / p90_ms / max_ms, received_per_s / mb_per_s / lost; the log case "
                "also vs_log_off / fsyncs_per_s / mean_fsync_ms); per thread "
                "count for learner (local_steps_per_s, remote_steps_per_s, ratio); per actor "
                "count for actors (aggregate_steps_per_s, per_actor_steps_per_s, "
                "bare_loop_steps_per_s, aggregate_vs_bare_loop)");
  AddFanoutRoleCommands(bench);
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
