#include "deploy/cli/generate_cmd.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "actor/envs/ant_maze_env.h"
#include "actor/envs/maze_specs.h"
#include "actor/experts/ant_maze_collector.h"
#include "actor/experts/d4rl_ant_collector.h"
#include "actor/experts/maze_collector.h"
#include "actor/experts/walker.h"
#include "common/cpu_cores.h"
#include "common/log/progress.h"
#include "common/perf/stats.h"
#include "deploy/cli/command.h"
#include "replay/datasets/npz_dataset.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string env;
  std::string kind;  // navigate | stitch | task; empty: the env's default
  int episodes = 0;
  int episode_steps = 0;
  double noise = -1;  // < 0: the family's (OGBench: point 0.5, ant 0.2)
  std::uint64_t seed = 0;
  int threads = 0;
  std::string walker;  // empty: the shipped one
  std::string out;
};

constexpr char kCommand[] = "dataset generate";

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

// The ant mazes: the walker driven by the BFS oracle (actor/experts/ant_maze_collector.h).
int RunAnt(const Options& o, const actor::AntMazeSpec& spec) {
  auto walker = actor::LoadWalker(o.walker);
  if (!walker.ok()) return Fail(kCommand, walker.status().message(), 2);
  actor::AntCollectOptions c = actor::DefaultAntCollectOptions(spec);
  if (o.kind == "task") return Fail(kCommand, "ant mazes collect navigate or stitch data", 2);
  if (o.kind == "navigate") c.kind = actor::DataKind::kNavigate;
  if (o.kind == "stitch") {
    c.kind = actor::DataKind::kStitch;
    c.episodes = 5000;
    c.episode_steps = 201;
  }
  if (o.episodes > 0) c.episodes = o.episodes;
  if (o.episode_steps > 0) c.episode_steps = o.episode_steps;
  if (o.noise >= 0) c.noise = o.noise;
  c.seed = o.seed;
  c.threads = o.threads > 0 ? o.threads : UsableCores();
  std::fprintf(stderr,
               "generating %s: %s data with the walker %s, %d episodes x %d steps, noise %.2f, "
               "seed %llu, %d threads\n",
               o.env.c_str(), c.kind == actor::DataKind::kStitch ? "stitch" : "navigate",
               o.walker.empty() ? actor::DefaultWalkerPath().c_str() : o.walker.c_str(), c.episodes,
               c.episode_steps, c.noise, static_cast<unsigned long long>(c.seed), c.threads);
  logging::Progress progress("episodes", c.episodes);
  progress.set_unit("episodes");
  c.progress = [&](int done, int) { progress.Update(done); };
  perf::Stopwatch sw;
  auto raw = actor::CollectAntMazeData(spec, *walker, c);
  if (raw.ok()) progress.Finish();
  return Finish(o, raw, c.episodes, sw.Seconds());
}

// D4RL's antmaze v2 names: the play / diverse procedure, written as D4RL's HDF5.
int RunD4rlAnt(const Options& o, const actor::AntMazeSpec& spec) {
  auto walker = actor::LoadWalker(o.walker);
  if (!walker.ok()) return Fail(kCommand, walker.status().message(), 2);
  if (!o.kind.empty()) return Fail(kCommand, "--kind does not apply to D4RL's antmaze names", 2);
  actor::D4rlAntCollectOptions c = actor::DefaultD4rlAntCollectOptions(spec);
  if (o.episodes > 0) c.episodes = o.episodes;
  if (o.episode_steps > 0) c.episode_steps = o.episode_steps;
  if (o.noise >= 0) c.noise = o.noise;
  c.seed = o.seed;
  c.threads = o.threads > 0 ? o.threads : UsableCores();
  std::fprintf(stderr,
               "generating %s: D4RL %s data with the walker, %d episodes x %d steps, noise %.2f, "
               "seed %llu, %d threads\n",
               o.env.c_str(), c.diverse ? "diverse" : "play", c.episodes, c.episode_steps, c.noise,
               static_cast<unsigned long long>(c.seed), c.threads);
  logging::Progress progress("episodes", c.episodes);
  progress.set_unit("episodes");
  c.progress = [&](int done, int) { progress.Update(done); };
  perf::Stopwatch sw;
  std::vector<float> goals;
  auto raw = actor::CollectD4rlAntMazeData(spec, *walker, c, &goals);
  if (!raw.ok()) return Fail(kCommand, raw.status().message());
  progress.Finish();
  if (Status s = actor::SaveD4rlAntMaze(o.out, *raw, goals); !s.ok()) {
    return Fail(kCommand, s.message());
  }
  std::fprintf(stderr, "wrote %s: %zu steps (D4RL HDF5) in %.1f s\n", o.out.c_str(),
               raw->timeouts.size(), sw.Seconds());
  return 0;
}

int Run(const Options& o) {
  if (auto ant = actor::FindAntMazeSpec(o.env); ant.ok()) {
    return ant->family == actor::AntFamily::kD4rl ? RunD4rlAnt(o, *ant) : RunAnt(o, *ant);
  }
  auto spec = actor::FindMazeSpec(o.env);
  if (!spec.ok()) {
    std::cerr << "dfc dataset generate: " << spec.status().message() << std::endl;
    return 2;
  }
  actor::MazeSpec collect_as = *spec;  // the kind asked for picks its default sizes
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
  auto raw = actor::CollectMazeData(*spec, c);
  if (raw.ok()) progress.Finish();
  return Finish(o, raw, c.episodes, sw.Seconds());
}

}  // namespace

void AddDatasetGenerateCommand(CLI::App& dataset) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = dataset.add_subcommand(
      "generate",
      "Collect a dataset of a simulated task with its expert (OGBench's BFS waypoint oracle, "
      "driving the ant's walker in ant mazes, with Gaussian noise), in OGBench's npz layout");
  cmd->add_option("--env", o->env,
                  "Task, e.g. pointmaze-medium-navigate-v0, pointmaze-teleport-stitch-v0, "
                  "pointmaze-tworoute-v0, pointmaze-risky-v0, antmaze-medium-navigate-v0")
      ->required();
  cmd->add_option("--kind", o->kind,
                  "navigate (random vertex goals), stitch (goals 4 cells away) or task (start -> "
                  "goal of the task); default: navigate / stitch as the name says, task for "
                  "tworoute and risky")
      ->check(CLI::IsMember({"navigate", "stitch", "task"}));
  cmd->add_option("--episodes", o->episodes,
                  "Episodes (default: navigate 1000, stitch 5000, task 200)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--episode-steps", o->episode_steps,
                  "Stored steps per episode (default: navigate 1001, stitch 201, task 401)")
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
  cmd->add_option("--out", o->out, "Output .npz file (written atomically)")->required();
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
