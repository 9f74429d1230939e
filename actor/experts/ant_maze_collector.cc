#include "actor/experts/ant_maze_collector.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "actor/envs/ant_mjcf.h"
#include "actor/envs/registry.h"
#include "actor/experts/episode_collection.h"
#include "actor/experts/maze_oracle.h"
#include "actor/experts/walker.h"
#include "common/rng.h"

namespace dfc::actor {
namespace {

constexpr int kObs = kAntQpos + kAntQvel;  // 29
constexpr double kGoalNoise = 1.0;         // OGBench's add_noise: U(-1, 1) x maze_unit / 4

constexpr std::uint64_t kSeedSalt = 0xA24BAED4963EE407ull;

// One thread's env and walker.
struct Worker {
  std::unique_ptr<AntMazeEnv> env;
  std::unique_ptr<LearnedPolicy> walker;
};

void CollectEpisode(Worker& w, const AntCollectOptions& o, int episode, EpisodeRows& out) {
  AntMazeEnv& env = *w.env;
  const MazeGrid& grid = env.grid();
  Rng rng(EpisodeSeed(o.seed, episode, kSeedSalt));
  const std::uint64_t env_seed = rng.Next();
  const std::vector<Cell> free_cells = grid.FreeCells();
  const std::vector<Cell> vertices = grid.VertexCells();
  MazeOracle oracle(grid);
  auto set_goal = [&](Cell goal) {
    const auto c = grid.Center(goal);
    env.set_goal_xy(c[0] + rng.Uniform(-kGoalNoise, kGoalNoise),
                    c[1] + rng.Uniform(-kGoalNoise, kGoalNoise));
    oracle.SetGoal(goal);
  };
  const Cell start = Pick(free_cells, rng);
  // Stitch: a cell 4 BFS steps away, or the start itself when there is none (OGBench).
  const std::vector<Cell> ring =
      o.kind == DataKind::kStitch ? CellsAtHops(grid, start, 4) : std::vector<Cell>{};
  const Cell goal = o.kind != DataKind::kStitch ? Pick(vertices, rng)
                    : ring.empty()              ? start
                                                : Pick(ring, rng);
  float obs[kObs], input[kObs], action[kAntActions], qpos[kAntQpos], qvel[kAntQvel];
  const std::size_t steps = static_cast<std::size_t>(o.episode_steps);
  out.obs.reserve(steps * kObs);
  out.actions.reserve(steps * kAntActions);
  out.qpos.reserve(steps * kAntQpos);
  out.qvel.reserve(steps * kAntQvel);
  out.terminals.reserve(steps);
  env.ResetAt(env_seed, start, obs);
  set_goal(goal);
  for (int t = 0; t < o.episode_steps; ++t) {
    const auto dir = oracle.Direction(env.xy());
    WalkerInput(obs, dir[0], dir[1], input);
    w.walker->Act(input, action, rng);  // at its mode (MakeWalker)
    for (float& a : action) {
      a = static_cast<float>(std::clamp(a + o.noise * rng.Normal(), -1.0, 1.0));
    }
    env.GetQpos(qpos);
    env.GetQvel(qvel);
    out.obs.insert(out.obs.end(), obs, obs + kObs);
    out.actions.insert(out.actions.end(), action, action + kAntActions);
    out.qpos.insert(out.qpos.end(), qpos, qpos + kAntQpos);
    out.qvel.insert(out.qvel.end(), qvel, qvel + kAntQvel);
    out.terminals.push_back(t + 1 == o.episode_steps ? 1 : 0);
    const StepResult r = env.Step(action, obs);
    if (r.truncated && t + 1 < o.episode_steps) {
      // MuJoCo refused the state (counted by the env): end the episode here, marked.
      out.terminals.back() = 1;
      break;
    }
    if (o.kind == DataKind::kNavigate && env.AtGoal()) {
      set_goal(Pick(vertices, rng));
    }
  }
}

}  // namespace

AntCollectOptions AntKindDefaults(const AntMazeSpec& maze, DataKind kind) {
  AntCollectOptions o;
  o.kind = kind;
  const DataShape shape = OgbenchDataShape(maze.map, kind);
  o.episodes = shape.episodes;
  o.episode_steps = shape.episode_steps;
  return o;
}

AntCollectOptions DefaultAntCollectOptions(const AntMazeSpec& maze) {
  const bool stitch = maze.env_name.find("-stitch") != std::string::npos;
  return AntKindDefaults(maze, stitch ? DataKind::kStitch : DataKind::kNavigate);
}

StatusOr<OgbenchEpisodes> CollectAntMazeData(const AntMazeSpec& maze, const PolicyFile& walker,
                                             AntCollectOptions o) {
  if (maze.family != AntFamily::kOgbench) {
    return Status::Error(maze.env_name +
                         " is a D4RL task: its play / diverse data comes from "
                         "CollectD4rlAntMazeData (d4rl_ant_collector.h)");
  }
  DFC_RETURN_IF_ERROR(CheckWalker(walker));
  if (o.kind == DataKind::kTask) {
    return Status::Error("ant mazes collect navigate or stitch data, not task data");
  }
  const AntCollectOptions defaults = AntKindDefaults(maze, o.kind);
  if (o.episodes <= 0) o.episodes = defaults.episodes;
  if (o.episode_steps <= 0) o.episode_steps = defaults.episode_steps;
  if (o.episode_steps < 2) {
    return Status::Error("episode_steps must be at least 2 (got " +
                         std::to_string(o.episode_steps) + ")");
  }
  DFC_ASSIGN_OR_RETURN(SharedModel model, AntMazeModel(*maze.map));
  const AntEnvOptions env_options{.terminate_at_goal = false, .max_episode_steps = o.episode_steps};
  std::vector<EpisodeRows> episodes(static_cast<std::size_t>(o.episodes));
  DFC_RETURN_IF_ERROR(ParallelEpisodes(
      o.episodes, o.threads, o.progress,
      [&]() -> StatusOr<Worker> {
        DFC_ASSIGN_OR_RETURN(std::unique_ptr<LearnedPolicy> policy, MakeWalker(walker));
        return Worker{std::make_unique<AntMazeEnv>(maze, model, env_options), std::move(policy)};
      },
      [&](Worker& w, int e) { CollectEpisode(w, o, e, episodes[e]); }));

  OgbenchEpisodes raw;
  raw.obs_dim = kObs;
  raw.action_dim = kAntActions;
  raw.qpos_dim = kAntQpos;
  raw.qvel_dim = kAntQvel;
  raw.env = maze.env_name;
  AppendEpisodes(episodes, raw);
  return raw;
}

}  // namespace dfc::actor
