#include "actor/experts/maze_collector.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/experts/maze_oracle.h"
#include "common/rng.h"
#include "common/tasks/task_registry.h"

namespace dfc::actor {
namespace {

std::uint64_t EpisodeSeed(std::uint64_t seed, int episode) {
  Rng mixer(seed ^ (0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(episode + 1)));
  return mixer.Next();
}

template <typename T>
const T& Pick(const std::vector<T>& v, Rng& rng) {
  return v[rng.Next() % v.size()];
}

// A cell exactly `hops` BFS steps from `from` (stitch goals); the farthest reachable if none.
Cell CellAtHops(const MazeGrid& grid, Cell from, int hops, Rng& rng) {
  const std::vector<int> dist = grid.Distances(from);
  std::vector<Cell> exact, all;
  int farthest = 0;
  for (const Cell c : grid.FreeCells()) {
    const int d = dist[grid.Index(c)];
    if (d == MazeGrid::kUnreachable || d == 0) continue;
    if (d == hops) exact.push_back(c);
    farthest = std::max(farthest, std::min(d, hops));
  }
  if (!exact.empty()) return Pick(exact, rng);
  for (const Cell c : grid.FreeCells()) {
    if (dist[grid.Index(c)] == farthest) all.push_back(c);
  }
  return all.empty() ? from : Pick(all, rng);
}

struct EpisodeBuffer {
  std::vector<float> obs, actions, qpos, qvel, rewards, masks;
  std::vector<std::uint8_t> terminals;
};

void CollectEpisode(PointMazeEnv& env, const CollectOptions& o, bool labelled, int episode,
                    EpisodeBuffer& out) {
  const MazeSpec& spec = env.maze();
  const MazeGrid& grid = env.grid();
  Rng rng(EpisodeSeed(o.seed, episode));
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

CollectOptions KindDefaults(DataKind kind) {
  CollectOptions o;
  o.kind = kind;
  switch (o.kind) {
    case DataKind::kNavigate:
      o.episodes = 1000;
      o.episode_steps = 1001;
      break;
    case DataKind::kStitch:
      o.episodes = 5000;
      o.episode_steps = 201;
      break;
    case DataKind::kTask:
      o.episodes = 200;
      o.episode_steps = 401;
      break;
  }
  return o;
}

}  // namespace

CollectOptions DefaultCollectOptions(const MazeSpec& spec) { return KindDefaults(spec.data_kind); }

int TaskEpisodeRoute(const MazeSpec& spec, std::uint64_t seed, int episode) {
  if (spec.routes.empty()) return -1;
  Rng rng(EpisodeSeed(seed, episode));
  rng.Next();
  return static_cast<int>(rng.Next() % spec.routes.size());
}

StatusOr<replay::OgbenchEpisodes> CollectMazeData(const MazeSpec& spec, CollectOptions o) {
  const CollectOptions defaults = KindDefaults(o.kind);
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
  std::vector<EpisodeBuffer> episodes(static_cast<std::size_t>(o.episodes));
  std::atomic<int> done{0};
  std::atomic<bool> failed{false};
  Status error = Status::Ok();
  const int threads = std::max(1, std::min(o.threads, o.episodes));
#pragma omp parallel num_threads(threads)
  {
    StatusOr<SharedModel> model = MazeModel(*spec.map);
    std::unique_ptr<PointMazeEnv> env;
    if (model.ok()) env = std::make_unique<PointMazeEnv>(spec, *model, env_options);
#pragma omp critical(dfc_collect_error)
    if (!model.ok() && !failed.exchange(true)) error = model.status();
#pragma omp for schedule(dynamic, 1)
    for (int e = 0; e < o.episodes; ++e) {
      if (!env) continue;
      CollectEpisode(*env, o, labelled, e, episodes[e]);
      const int finished = done.fetch_add(1) + 1;
      if (o.progress) {
#pragma omp critical(dfc_collect_progress)
        o.progress(finished, o.episodes);
      }
    }
  }
  if (failed) return error;

  replay::OgbenchEpisodes raw;
  raw.obs_dim = raw.action_dim = raw.qpos_dim = raw.qvel_dim = 2;
  raw.env = spec.env_name;  // so that `dfc dataset info FILE` needs no --env
  const std::size_t rows = static_cast<std::size_t>(o.episodes) * o.episode_steps;
  raw.observations.reserve(rows * 2);
  raw.actions.reserve(rows * 2);
  raw.qpos.reserve(rows * 2);
  raw.qvel.reserve(rows * 2);
  raw.terminals.reserve(rows);
  for (EpisodeBuffer& e : episodes) {
    auto append = [](std::vector<float>& to, const std::vector<float>& from) {
      to.insert(to.end(), from.begin(), from.end());
    };
    append(raw.observations, e.obs);
    append(raw.actions, e.actions);
    append(raw.qpos, e.qpos);
    append(raw.qvel, e.qvel);
    append(raw.rewards, e.rewards);
    append(raw.masks, e.masks);
    raw.terminals.insert(raw.terminals.end(), e.terminals.begin(), e.terminals.end());
    e = EpisodeBuffer{};
  }
  return raw;
}

}  // namespace dfc::actor
