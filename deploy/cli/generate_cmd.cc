#include "deploy/cli/generate_cmd.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actor/envs/ant_maze_env.h"
#include "actor/envs/maze_specs.h"
#include "actor/experts/ant_maze_collector.h"
#include "actor/experts/d4rl_ant_collector.h"
#include "actor/experts/maze_collector.h"
#include "actor/experts/walker.h"
#include "common/cpu_cores.h"
#include "common/log/progress.h"
#include "common/perf/stats.h"
#include "common/tasks/task_registry.h"
#include "common/tasks/task_table.h"
#include "deploy/cli/command.h"
#include "deploy/cli/manip_generate.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/npz_dataset.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string env;
  std::string kind;  // navigate | stitch | task | play | noisy; empty: the env's default
  int episodes = 0;
  int episode_steps = 0;
  double noise = -1;  // < 0: the family's (OGBench: point 0.5, ant 0.2)
  std::uint64_t seed = 0;
  int threads = 0;
  std::string walker;  // empty: the shipped one
  std::string out;
};

constexpr char kCommand[] = "dataset generate";

// The D4RL ant collector's arrays as D4RL's HDF5, with each row's collection goal under
// infos/goal; replay's writer is atomic. The collector itself writes nothing (actor/ links no
// storage, docs/architecture.md "Layers and library targets").
Status SaveD4rlAntMaze(const std::string& path, const replay::D4rlArrays& arrays,
                       const std::vector<float>& goals) {
  replay::D4rlWriteOptions w;
  w.extra_infos["goal"] = goals;
  w.metadata_strings["algorithm"] = "dfc walker + BFS waypoints (D4RL antmaze procedure)";
  return replay::SaveD4rlHdf5(arrays, path, w);
}

// What both families print and write once their episodes are in.
int Finish(const Options& o, const StatusOr<replay::OgbenchEpisodes>& raw, int episodes,
           double seconds) {
  if (!raw.ok()) return Fail(kCommand, raw.status().message());
  const Status s = replay::SaveOgbenchNpz(o.out, *raw);
  if (!s.ok()) return Fail(kCommand, s.message());
  std::fprintf(stderr,
               "wrote %s: %lld stored steps (%lld transitions) in %.1f s (%.0f env steps/s)\n",
               o.out.c_str(), static_cast<long long>(raw->rows()),
               static_cast<long long>(raw->rows() - episodes), seconds,
               static_cast<double>(raw->rows()) / std::max(seconds, 1e-9));
  return 0;
}

int Run(const Options& o) {
  DFC_ASSIGN_OR_FAIL(const tasks::TaskInfo task,
                     tasks::FindTaskFor(o.env, tasks::Capability::kGenerate), kCommand, 2);
  // The output's folder is made before collecting, so that `--out data/x.npz` works and a folder
  // that cannot be made fails at once rather than after minutes of collection.
  const std::filesystem::path parent = std::filesystem::path(o.out).parent_path();
  std::error_code dir_error;
  if (!parent.empty()) std::filesystem::create_directories(parent, dir_error);
  if (dir_error) {
    return Fail(kCommand,
                "--out " + o.out + ": cannot create its folder " + parent.string() + " (" +
                    dir_error.message() + "); give a writable path",
                1);
  }
  const bool manip_kind = o.kind == "play" || o.kind == "noisy";
  if (task.body == tasks::Body::kArm) {
    if (!o.kind.empty() && !manip_kind) {
      return Fail(kCommand,
                  "--kind " + o.kind + " does not apply to " + o.env +
                      " (manipulation data: play or noisy)",
                  2);
    }
    if (o.noise >= 0 || !o.walker.empty()) {
      return Fail(kCommand,
                  std::string(o.noise >= 0 ? "--noise" : "--walker") + " does not apply to " +
                      o.env + " (the manipulation oracles use OGBench's noise levels)",
                  2);
    }
    const Status s = GenerateManipData(task,
                                       {.kind = o.kind,
                                        .episodes = o.episodes,
                                        .episode_steps = o.episode_steps,
                                        .seed = o.seed,
                                        .threads = o.threads},
                                       o.out, "generating");
    return s.ok() ? 0 : Fail(kCommand, s.message());
  }
  if (manip_kind) {
    return Fail(kCommand,
                "--kind " + o.kind +
                    " is for the manipulation tasks (cube, scene, "
                    "puzzle); " +
                    o.env + " takes navigate, stitch or task",
                2);
  }
  if (task.body == tasks::Body::kAnt) {
    DFC_ASSIGN_OR_FAIL(const auto ant, actor::FindAntMazeSpec(o.env), kCommand, 2);
    if (!o.kind.empty() && (o.kind == "task" || ant.family == actor::AntFamily::kD4rl)) {
      return Fail(kCommand,
                  "--kind " + o.kind + " does not apply to " + o.env +
                      " (OGBench ant mazes: navigate or stitch; D4RL names: none)",
                  2);
    }
    DFC_ASSIGN_OR_FAIL(const actor::PolicyFile walker, actor::LoadWalker(o.walker), kCommand, 2);
    const Status s = GenerateAntData(ant, walker,
                                     {.kind = o.kind,
                                      .episodes = o.episodes,
                                      .episode_steps = o.episode_steps,
                                      .noise = o.noise,
                                      .seed = o.seed,
                                      .threads = o.threads},
                                     o.out, "generating");
    return s.ok() ? 0 : Fail(kCommand, s.message());
  }
  DFC_ASSIGN_OR_FAIL(const actor::MazeSpec spec, actor::FindMazeSpec(o.env), kCommand, 2);
  actor::MazeSpec collect_as = spec;  // the kind asked for picks its default sizes
  if (o.kind == "navigate") collect_as.data_kind = actor::DataKind::kNavigate;
  if (o.kind == "stitch") collect_as.data_kind = actor::DataKind::kStitch;
  if (o.kind == "task") collect_as.data_kind = actor::DataKind::kTask;
  actor::CollectOptions c = actor::DefaultCollectOptions(collect_as);
  if (o.episodes > 0) c.episodes = o.episodes;
  if (o.episode_steps > 0) c.episode_steps = o.episode_steps;
  c.noise = o.noise >= 0 ? o.noise : 0.5;
  c.seed = o.seed;
  c.threads = o.threads > 0 ? o.threads : UsableCores();
  const char* kind_name = c.kind == actor::DataKind::kNavigate ? "navigate"
                          : c.kind == actor::DataKind::kStitch ? "stitch"
                                                               : "task";
  std::fprintf(stderr, "generating %s: %s data, %d episodes x %d steps, noise %.2f, seed %llu\n",
               o.env.c_str(), kind_name, c.episodes, c.episode_steps, c.noise,
               static_cast<unsigned long long>(c.seed));
  logging::Progress progress("episodes", c.episodes);
  progress.set_unit("episodes");
  c.progress = [&](int done, int) { progress.Update(done); };
  perf::Stopwatch sw;
  auto raw = actor::CollectMazeData(spec, c);
  if (raw.ok()) progress.Finish();
  return Finish(o, raw, c.episodes, sw.Seconds());
}

}  // namespace

Status GenerateAntData(const actor::AntMazeSpec& spec, const actor::PolicyFile& walker,
                       const AntGenerateOptions& g, const std::string& out,
                       const std::string& verb) {
  const int threads = g.threads > 0 ? g.threads : UsableCores();
  perf::Stopwatch sw;
  std::optional<logging::Progress> progress;
  // The header line and the progress bar, once the sizes are known.
  auto start = [&](const std::string& what, int episodes, int steps, double noise) {
    std::fprintf(stderr,
                 "%s %s: %s data with the walker, %d episodes x %d steps, noise %.2f, seed %llu, "
                 "%d threads -> %s\n",
                 verb.c_str(), spec.env_name.c_str(), what.c_str(), episodes, steps, noise,
                 static_cast<unsigned long long>(g.seed), threads, out.c_str());
    progress.emplace("episodes", episodes);
    progress->set_unit("episodes");
    return [&](int done, int) { progress->Update(done); };
  };
  if (spec.family == actor::AntFamily::kD4rl) {
    actor::D4rlAntCollectOptions c = actor::DefaultD4rlAntCollectOptions(spec);
    if (g.episodes > 0) c.episodes = g.episodes;
    if (g.episode_steps > 0) c.episode_steps = g.episode_steps;
    if (g.noise >= 0) c.noise = g.noise;
    c.seed = g.seed;
    c.threads = threads;
    c.progress = start(c.multistart ? "D4RL multistart" : "D4RL single-start (S cell)", c.episodes,
                       c.episode_steps, c.noise);
    std::vector<float> goals;
    DFC_ASSIGN_OR_RETURN(auto raw, actor::CollectD4rlAntMazeData(spec, walker, c, &goals));
    progress->Finish();
    DFC_RETURN_IF_ERROR(SaveD4rlAntMaze(out, raw, goals));
    std::fprintf(stderr, "wrote %s: %zu steps (D4RL HDF5) in %.1f s\n", out.c_str(),
                 raw.timeouts.size(), sw.Seconds());
    return Status::Ok();
  }
  actor::AntCollectOptions c = actor::DefaultAntCollectOptions(spec);
  if (g.kind == "navigate") c = actor::AntKindDefaults(spec, actor::DataKind::kNavigate);
  if (g.kind == "stitch") c = actor::AntKindDefaults(spec, actor::DataKind::kStitch);
  if (g.episodes > 0) c.episodes = g.episodes;
  if (g.episode_steps > 0) c.episode_steps = g.episode_steps;
  if (g.noise >= 0) c.noise = g.noise;
  c.seed = g.seed;
  c.threads = threads;
  c.progress = start(c.kind == actor::DataKind::kStitch ? "stitch" : "navigate", c.episodes,
                     c.episode_steps, c.noise);
  DFC_ASSIGN_OR_RETURN(auto raw, actor::CollectAntMazeData(spec, walker, c));
  progress->Finish();
  DFC_RETURN_IF_ERROR(replay::SaveOgbenchNpz(out, raw));
  std::fprintf(stderr, "wrote %s: %lld stored steps in %.1f s (%.0f env steps/s)\n", out.c_str(),
               static_cast<long long>(raw.rows()), sw.Seconds(),
               static_cast<double>(raw.rows()) / std::max(sw.Seconds(), 1e-9));
  return Status::Ok();
}

void AddDatasetGenerateCommand(CLI::App& dataset) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = dataset.add_subcommand(
      "generate",
      "Collect a dataset of a simulated task with its expert (OGBench's BFS waypoint oracle, "
      "driving the ant's walker in ant mazes, with Gaussian noise; OGBench's plan (play) or "
      "Markov (noisy) oracles on the UR5e for cube / scene / puzzle, which also write the -val "
      "file), in OGBench's npz layout; D4RL antmaze names (antmaze-medium-play-v2, ...) follow "
      "D4RL's procedure and HDF5");
  cmd->add_option(
         "--env", o->env,
         "Task, one dfc generates data for: " + tasks::TaskNamesHelp(tasks::Capability::kGenerate) +
             "; OGBench's goal-conditioned dataset names (pointmaze-medium-navigate-v0, "
             "...) are accepted here: they name the data")
      ->required();
  cmd->add_option("--kind", o->kind,
                  "navigate (random vertex goals), stitch (goals 4 cells away) or task (start -> "
                  "goal of the task); default: navigate / stitch as the name says, task for "
                  "tworoute and risky. Manipulation: play (the plan oracle) or noisy (the Markov "
                  "oracle with action noise); default: as the name says (-singletask names: play)")
      ->check(CLI::IsMember({"navigate", "stitch", "task", "play", "noisy"}));
  cmd->add_option("--episodes", o->episodes,
                  "Episodes (default: navigate 1000 (giant 500), stitch 5000, task 200; D4RL "
                  "antmaze 1000; manipulation 1000, cube-triple 3000, cube-quadruple 5000, plus "
                  "a tenth as many in the -val file)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--episode-steps", o->episode_steps,
                  "Stored steps per episode (default: navigate 1001 (giant 2001), stitch 201, "
                  "task 401; D4RL antmaze 1001; manipulation 1001)")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--noise", o->noise,
                  "Std of the Gaussian action noise (default OGBench's: pointmaze 0.5, ant 0.2)")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--walker", o->walker,
                  "Ant mazes: the walker policy file (default: the shipped "
                  "actor/experts/weights/ant-xy-walker.dfcpol)");
  cmd->add_option("--seed", o->seed, "Seed; the dataset is a pure function of it")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads,
                  "Collector threads (default: the usable cores, sched_getaffinity); the data "
                  "does not depend on it");
  cmd->add_option("--out", o->out,
                  "Output file, written atomically: OGBench's .npz, or D4RL's HDF5 for D4RL "
                  "antmaze names; manipulation also writes X-val.npz beside X.npz")
      ->required();
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
