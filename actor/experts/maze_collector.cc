#include "actor/experts/maze_collector.h"

#include <algorithm>
#include <memory>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/experts/episode_collection.h"
#include "actor/experts/maze_oracle.h"
#include "common/rng.h"
#include "common/tasks/task_registry.h"

namespace dfc::actor {
namespace {

constexpr std::uint64_t kSeedSalt = 0x9E3779B97F4A7C15ull;

// A cell exactly `hops` BFS steps from `from` (stitch goals); the farthest reachable if none.
Cell CellAtHops(const MazeGrid& grid, Cell from, int hops, Rng& rng) {
  const std::vector<Cell> exact = CellsAtHops(grid, from, hops);
  if (!exact.empty()) return Pick(exact, rng);
  const std::vector<int> dist = grid.Distances(from);
  int farthest = 0;
  for (const Cell c : grid.FreeCells()) {
    const int d = dist[grid.Index(c)];
    if (d != MazeGrid::kUnreachable && d != 0) farthest = std::max(farthest, std::min(d, hops));
  }
  std::vector<Cell> all;
  for (const Cell c : grid.FreeCells()) {
    if (dist[grid.Index(c)] == farthest) all.push_back(c);
  }
  return all.empty() ? from : Pick(all, rng);
}

void CollectEpisode(PointMazeEnv& env, const CollectOptions& o, bool labelled, int episode,
                    EpisodeRows& out) {
  const MazeSpec& spec = env.maze();
  const MazeGrid& grid = env.grid();
  Rng rng(EpisodeSeed(o.seed, episode, kSeedSalt));
  const std::uint64_t env_seed = rng.Next();
  const int route = spec.routes.empty() ? -1 : static_cast<int>(rng.Next() % spec.routes.size());
  MazeOracle oracle(grid);
  const std::vector<Cell> blocked = route >= 0 ? spec.routes[route].blocked : std::vector<Cell>{};
  float obs[2], action[2], qpos[2], qvel[2];
  const std::vector<Cell> vertices = grid.VertexCells();
  const std::vector<Cell> free_cells = grid.FreeCells();
  auto new_goal = [&](Cell from) {
    const Cell goal =
        o.kind == DataKind::kStitch ? CellAtHops(grid, from, 4, rng) : Pick(vertices, rng);
    env.set_goal(goal);
    oracle.SetGoal(goal, blocked);
  };
  if (o.kind == DataKind::kTask) {
    env.Reset(env_seed, obs);
    oracle.SetGoal(spec.goal, blocked);
  } else {
    const Cell start = Pick(free_cells, rng);
    env.ResetAt(env_seed, start, obs);
    new_goal(start);
  }
  for (int t = 0; t < o.episode_steps; ++t) {
    const auto dir = oracle.Direction(env.xy());
    for (int i = 0; i < 2; ++i) {
      action[i] = static_cast<float>(std::clamp(dir[i] + o.noise * rng.Normal(), -1.0, 1.0));
    }
    env.GetQpos(qpos);
    env.GetQvel(qvel);
    out.obs.insert(out.obs.end(), obs, obs + 2);
    out.actions.insert(out.actions.end(), action, action + 2);
    out.qpos.insert(out.qpos.end(), qpos, qpos + 2);
    out.qvel.insert(out.qvel.end(), qvel, qvel + 2);
    const StepResult r = env.Step(action, obs);
    out.terminals.push_back(t + 1 == o.episode_steps ? 1 : 0);
    if (labelled) {
      out.rewards.push_back(r.reward);
      out.masks.push_back(r.success ? 0.0f : 1.0f);
    }
    // Only navigate draws a new goal on arrival; a stitch episode keeps its goal 4 cells away
    // (generate_locomaze.py), so its data is short, local pieces to be stitched.
    if (o.kind == DataKind::kNavigate && env.AtGoal()) {
      new_goal(grid.CellAt(env.xy()[0], env.xy()[1]));
    }
  }
}

CollectOptions KindDefaults(const MazeSpec& spec, DataKind kind) {
  CollectOptions o;
  o.kind = kind;
  const DataShape shape = OgbenchDataShape(spec.map, kind);
  o.episodes = shape.episodes;
  o.episode_steps = shape.episode_steps;
  return o;
}

}  // namespace

CollectOptions DefaultCollectOptions(const MazeSpec& spec) {
  return KindDefaults(spec, spec.data_kind);
}

int TaskEpisodeRoute(const MazeSpec& spec, std::uint64_t seed, int episode) {
  if (spec.routes.empty()) return -1;
  Rng rng(EpisodeSeed(seed, episode, kSeedSalt));
  rng.Next();
  return static_cast<int>(rng.Next() % spec.routes.size());
}

StatusOr<OgbenchEpisodes> CollectMazeData(const MazeSpec& spec, CollectOptions o) {
  const CollectOptions defaults = KindDefaults(spec, o.kind);
  if (o.episodes <= 0) o.episodes = defaults.episodes;
  if (o.episode_steps <= 0) o.episode_steps = defaults.episode_steps;
  if (o.episode_steps < 2) {
    return Status::Error("episode_steps must be at least 2 (got " +
                         std::to_string(o.episode_steps) + ")");
  }
  DFC_ASSIGN_OR_RETURN(auto info, tasks::FindTask(spec.env_name));
  const bool labelled = !info.success.has_value();  // rewards cannot be relabelled from qpos

  MazeEnvOptions env_options;
  env_options.terminate_at_goal = false;
  env_options.max_episode_steps = o.episode_steps;
  std::vector<EpisodeRows> episodes(static_cast<std::size_t>(o.episodes));
  DFC_RETURN_IF_ERROR(ParallelEpisodes(
      o.episodes, o.threads, o.progress,
      [&]() -> StatusOr<std::unique_ptr<PointMazeEnv>> {
        DFC_ASSIGN_OR_RETURN(SharedModel model, MazeModel(*spec.map));
        return std::make_unique<PointMazeEnv>(spec, model, env_options);
      },
      [&](std::unique_ptr<PointMazeEnv>& env, int e) {
        CollectEpisode(*env, o, labelled, e, episodes[e]);
      }));

  OgbenchEpisodes raw;
  raw.obs_dim = raw.action_dim = raw.qpos_dim = raw.qvel_dim = 2;
  raw.env = spec.env_name;  // so that `dfc dataset info FILE` needs no --env
  const std::size_t rows = static_cast<std::size_t>(o.episodes) * o.episode_steps;
  raw.observations.reserve(rows * 2);
  raw.actions.reserve(rows * 2);
  raw.qpos.reserve(rows * 2);
  raw.qvel.reserve(rows * 2);
  raw.terminals.reserve(rows);
  AppendEpisodes(episodes, raw);
  return raw;
}

}  // namespace dfc::actor
