#include "actor/experts/d4rl_ant_collector.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "actor/envs/ant_mjcf.h"
#include "actor/envs/registry.h"
#include "actor/experts/d4rl_waypoints.h"
#include "actor/experts/episode_collection.h"
#include "actor/experts/walker.h"
#include "common/rng.h"

namespace dfc::actor {
namespace {

constexpr int kObs = kAntQpos + kAntQvel;

// D4RL's goal jitter, U(0, 1) + U(0, 0.5) per coordinate.
std::array<double, 2> Jittered(Cell c, Rng& rng) {
  const auto xy = tasks::CellCenter(c);
  return {xy[0] + rng.Uniform(0, 1) + rng.Uniform(0, 0.5),
          xy[1] + rng.Uniform(0, 1) + rng.Uniform(0, 0.5)};
}

bool IsIn(Cell c, const std::vector<Cell>& cells) {
  return std::any_of(cells.begin(), cells.end(), [&](Cell g) { return g.i == c.i && g.j == c.j; });
}

// D4RL's multistart cells: the free cells of the data map, its G cells excepted (D4RL's reset
// map turns R into free and G into wall).
std::vector<Cell> MultistartCells(const MazeGrid& grid, const std::vector<Cell>& goals) {
  std::vector<Cell> cells;
  for (const Cell c : grid.FreeCells()) {
    if (!IsIn(c, goals)) cells.push_back(c);
  }
  return cells;
}

constexpr std::uint64_t kSeedSalt = 0xD1B54A32D192ED03ull;

// D4RL's columns beside OGBench's: the goal of each row and the time-limit flag.
struct EpisodeBuffer {
  std::vector<float> obs, actions, qpos, qvel, goals, waypoints, timeouts;
};

void CollectEpisode(AntMazeEnv& env, LearnedPolicy& walker, const D4rlAntCollectOptions& o,
                    const std::vector<Cell>& goals, const std::vector<Cell>& starts, int episode,
                    EpisodeBuffer& out) {
  const MazeGrid& grid = env.grid();
  Rng rng(EpisodeSeed(o.seed, episode, kSeedSalt));
  const std::uint64_t env_seed = rng.Next();
  const Cell goal_cell = goals[rng.Next() % goals.size()];
  float obs[kObs], input[kObs], action[kAntActions], qpos[kAntQpos], qvel[kAntQvel];
  if (o.multistart) {
    const auto centre = grid.Center(starts[rng.Next() % starts.size()]);
    const double x = centre[0] + rng.Uniform(0, 1);
    const double y = centre[1] + rng.Uniform(0, 1);
    env.ResetAtXy(env_seed, {std::max(x, 0.0), std::max(y, 0.0)}, obs);
  } else {
    env.Reset(env_seed, obs);  // the S cell, D4RL's reset noise
  }
  const auto goal = Jittered(goal_cell, rng);
  env.set_goal_xy(goal[0], goal[1]);
  D4rlWaypoints waypoints(grid);
  waypoints.SetGoal(goal);
  const std::size_t steps = static_cast<std::size_t>(o.episode_steps);
  out.obs.reserve(steps * kObs);
  out.actions.reserve(steps * kAntActions);
  out.qpos.reserve(steps * kAntQpos);
  out.qvel.reserve(steps * kAntQvel);
  out.goals.reserve(steps * 2);
  out.waypoints.reserve(steps * 2);
  out.timeouts.reserve(steps);
  for (int t = 0; t < o.episode_steps; ++t) {
    const auto xy = env.xy();
    const auto waypoint = waypoints.Waypoint(xy, rng);
    const double dx = waypoint[0] - xy[0], dy = waypoint[1] - xy[1];
    const double norm = std::max(std::hypot(dx, dy), 1e-6);
    WalkerInput(obs, dx / norm, dy / norm, input);
    walker.Act(input, action, rng);
    for (float& a : action) {
      a = static_cast<float>(std::clamp(a + o.noise * rng.Normal(), -1.0, 1.0));
    }
    out.obs.insert(out.obs.end(), obs, obs + kObs);
    out.actions.insert(out.actions.end(), action, action + kAntActions);
    out.goals.insert(out.goals.end(), {static_cast<float>(goal[0]), static_cast<float>(goal[1])});
    out.waypoints.insert(out.waypoints.end(),
                         {static_cast<float>(waypoint[0]), static_cast<float>(waypoint[1])});
    out.timeouts.push_back(t + 1 == o.episode_steps ? 1.0f : 0.0f);
    const StepResult r = env.Step(action, obs);
    env.GetQpos(qpos);  // after the step, as D4RL reads env.physics.data
    env.GetQvel(qvel);
    out.qpos.insert(out.qpos.end(), qpos, qpos + kAntQpos);
    out.qvel.insert(out.qvel.end(), qvel, qvel + kAntQvel);
    if (r.truncated && t + 1 < o.episode_steps) {  // MuJoCo refused the state: end here, marked
      out.timeouts.back() = 1.0f;
      break;
    }
  }
}

}  // namespace

std::vector<Cell> D4rlDataGoalCells(const std::string& map) {
  if (map == "umaze") return {{3, 1}};
  if (map == "medium") return {{2, 6}, {5, 1}, {6, 5}};
  return {{1, 6}, {3, 5}, {3, 10}, {5, 2}, {7, 4}, {7, 6}, {7, 9}};  // large
}

D4rlAntCollectOptions DefaultD4rlAntCollectOptions(const AntMazeSpec& maze) {
  D4rlAntCollectOptions o;
  // d4rl/locomotion/__init__.py: only umaze's v2 file is "multistart_False".
  o.multistart = maze.env_name.rfind("antmaze-umaze-v", 0) != 0;
  return o;
}

StatusOr<D4rlArrays> CollectD4rlAntMazeData(const AntMazeSpec& maze, const PolicyFile& walker,
                                            D4rlAntCollectOptions o, std::vector<float>* goals_out,
                                            std::vector<float>* waypoints_out) {
  if (maze.family != AntFamily::kD4rl) {
    return Status::Error(maze.env_name + " is an OGBench task; its data is navigate / stitch");
  }
  DFC_RETURN_IF_ERROR(CheckWalker(walker));
  if (o.episodes <= 0 || o.episode_steps < 2) {
    return Status::Error("need at least 1 episode of at least 2 steps");
  }
  DFC_ASSIGN_OR_RETURN(SharedModel model, AntMazeModel(*maze.map));
  const std::vector<Cell> goals = D4rlDataGoalCells(maze.map->name);
  const std::vector<Cell> starts = MultistartCells(MazeGrid(*maze.map), goals);
  const AntEnvOptions env_options{.terminate_at_goal = false, .max_episode_steps = o.episode_steps};
  std::vector<EpisodeBuffer> episodes(static_cast<std::size_t>(o.episodes));
  struct Worker {
    std::unique_ptr<AntMazeEnv> env;
    std::unique_ptr<LearnedPolicy> walker;
  };
  DFC_RETURN_IF_ERROR(ParallelEpisodes(
      o.episodes, o.threads, o.progress,
      [&]() -> StatusOr<Worker> {
        DFC_ASSIGN_OR_RETURN(std::unique_ptr<LearnedPolicy> policy, MakeWalker(walker));
        return Worker{std::make_unique<AntMazeEnv>(maze, model, env_options), std::move(policy)};
      },
      [&](Worker& w, int e) {
        CollectEpisode(*w.env, *w.walker, o, goals, starts, e, episodes[e]);
      }));

  D4rlArrays a;
  a.obs_dim = kObs;
  a.action_dim = kAntActions;
  a.qpos_dim = kAntQpos;
  a.qvel_dim = kAntQvel;
  std::vector<float> goal_column, waypoint_column;
  for (EpisodeBuffer& e : episodes) {
    a.observations.insert(a.observations.end(), e.obs.begin(), e.obs.end());
    a.actions.insert(a.actions.end(), e.actions.begin(), e.actions.end());
    a.qpos.insert(a.qpos.end(), e.qpos.begin(), e.qpos.end());
    a.qvel.insert(a.qvel.end(), e.qvel.begin(), e.qvel.end());
    a.timeouts.insert(a.timeouts.end(), e.timeouts.begin(), e.timeouts.end());
    goal_column.insert(goal_column.end(), e.goals.begin(), e.goals.end());
    if (waypoints_out != nullptr) {
      waypoint_column.insert(waypoint_column.end(), e.waypoints.begin(), e.waypoints.end());
    }
    e = EpisodeBuffer{};
  }
  // D4RL's relabelling against the evaluation task's goal, jittered once for the dataset.
  Rng label_rng(o.seed ^ 0x5EEDC0DEull);
  const auto target = Jittered(maze.goal, label_rng);
  const std::size_t n = a.timeouts.size();
  a.rewards.assign(n, 0.0f);
  for (std::size_t t = 0; t + 1 < n; ++t) {
    const float* next = &a.observations[(t + 1) * kObs];
    a.rewards[t] = std::hypot(next[0] - target[0], next[1] - target[1]) <= maze.success_threshold
                       ? 1.0f
                       : 0.0f;
  }
  a.terminals = a.rewards;
  if (goals_out != nullptr) *goals_out = std::move(goal_column);
  if (waypoints_out != nullptr) *waypoints_out = std::move(waypoint_column);
  return a;
}

}  // namespace dfc::actor
