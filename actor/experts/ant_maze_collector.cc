#include "actor/experts/ant_maze_collector.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <vector>

#include "actor/envs/ant_mjcf.h"
#include "actor/envs/registry.h"
#include "actor/experts/maze_oracle.h"
#include "common/rng.h"

namespace dfc::actor {
namespace {

constexpr int kObs = kAntQpos + kAntQvel;  // 29
constexpr double kGoalNoise = 1.0;         // OGBench's add_noise: U(-1, 1) x maze_unit / 4

std::uint64_t EpisodeSeed(std::uint64_t seed, int episode) {
  Rng mixer(seed ^ (0xA24BAED4963EE407ull * static_cast<std::uint64_t>(episode + 1)));
  return mixer.Next();
}

Cell Pick(const std::vector<Cell>& v, Rng& rng) { return v[rng.Next() % v.size()]; }

// A cell exactly `hops` BFS steps from `from`; `from` itself when there is none (OGBench).
Cell CellAtHops(const MazeGrid& grid, Cell from, int hops, Rng& rng) {
  const std::vector<int> dist = grid.Distances(from);
  std::vector<Cell> exact;
  for (const Cell c : grid.FreeCells()) {
    if (dist[grid.Index(c)] == hops) exact.push_back(c);
  }
  return exact.empty() ? from : Pick(exact, rng);
}

struct EpisodeBuffer {
  std::vector<float> obs, actions, qpos, qvel;
  std::vector<std::uint8_t> terminals;
};

// One thread's env, oracle and walker.
struct Worker {
  std::unique_ptr<AntMazeEnv> env;
  std::unique_ptr<LearnedPolicy> walker;
};

void CollectEpisode(Worker& w, const AntCollectOptions& o, int episode, EpisodeBuffer& out) {
  AntMazeEnv& env = *w.env;
  const MazeGrid& grid = env.grid();
  Rng rng(EpisodeSeed(o.seed, episode));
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
  const Cell goal =
      o.kind == DataKind::kStitch ? CellAtHops(grid, start, 4, rng) : Pick(vertices, rng);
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
    std::copy(obs + 2, obs + kObs, input);
    input[kObs - 2] = static_cast<float>(dir[0]);
    input[kObs - 1] = static_cast<float>(dir[1]);
    w.walker->Act(input, action, rng);  // deterministic: the mode, as OGBench's temperature 0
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

AntCollectOptions DefaultAntCollectOptions(const AntMazeSpec& maze) {
  AntCollectOptions o;
  const bool stitch = maze.env_name.find("-stitch") != std::string::npos;
  o.kind = stitch ? DataKind::kStitch : DataKind::kNavigate;
  o.episodes = stitch ? 5000 : 1000;
  const bool giant = maze.env_name.find("giant") != std::string::npos;
  o.episode_steps = stitch ? 201 : (giant ? 2001 : 1001);
  return o;
}

StatusOr<replay::OgbenchEpisodes> CollectAntMazeData(const AntMazeSpec& maze,
                                                     const PolicyFile& walker,
                                                     AntCollectOptions o) {
  if (maze.family != AntFamily::kOgbench) {
    return Status::Error(maze.env_name +
                         ": D4RL's play / diverse collection is not built yet; generate an "
                         "OGBench ant maze (antmaze-medium-navigate-v0, ...) or bring the D4RL "
                         "file");
  }
  if (walker.kind != PolicyKind::kGaussian || walker.obs_dim != kObs ||
      walker.action_dim != kAntActions) {
    return Status::Error(std::string("the walker must be a gaussian policy of 29 inputs and 8 "
                                     "actions (SAC on ant-xy-v0); this one is ") +
                         PolicyKindName(walker.kind) + " " + std::to_string(walker.obs_dim) +
                         " -> " + std::to_string(walker.action_dim) + " (trained on " +
                         (walker.env.empty() ? "?" : walker.env) + ")");
  }
  if (o.kind == DataKind::kTask) {
    return Status::Error("ant mazes collect navigate or stitch data, not task data");
  }
  const AntCollectOptions defaults = DefaultAntCollectOptions(maze);
  if (o.episodes <= 0) o.episodes = defaults.episodes;
  if (o.episode_steps <= 0) {
    o.episode_steps = o.kind == DataKind::kStitch ? 201 : defaults.episode_steps;
  }
  if (o.episode_steps < 2) {
    return Status::Error("episode_steps must be at least 2 (got " +
                         std::to_string(o.episode_steps) + ")");
  }
  DFC_ASSIGN_OR_RETURN(SharedModel model, AntMazeModel(*maze.map));
  const AntEnvOptions env_options{.terminate_at_goal = false, .max_episode_steps = o.episode_steps};
  std::vector<EpisodeBuffer> episodes(static_cast<std::size_t>(o.episodes));
  std::atomic<int> done{0};
  const int threads = std::max(1, std::min(o.threads, o.episodes));
  Status error = Status::Ok();
#pragma omp parallel num_threads(threads)
  {
    Worker w;
    w.env = std::make_unique<AntMazeEnv>(maze, model, env_options);
    auto policy = MakePolicy(walker);
    if (policy.ok()) {
      w.walker = std::move(policy).value();
      w.walker->set_deterministic(true);
    } else {
#pragma omp critical(dfc_ant_collect_error)
      error = policy.status();
    }
#pragma omp for schedule(dynamic, 1)
    for (int e = 0; e < o.episodes; ++e) {
      if (!w.walker) continue;
      CollectEpisode(w, o, e, episodes[e]);
      const int finished = done.fetch_add(1) + 1;
      if (o.progress) {
#pragma omp critical(dfc_ant_collect_progress)
        o.progress(finished, o.episodes);
      }
    }
  }
  DFC_RETURN_IF_ERROR(error);

  replay::OgbenchEpisodes raw;
  raw.obs_dim = kObs;
  raw.action_dim = kAntActions;
  raw.qpos_dim = kAntQpos;
  raw.qvel_dim = kAntQvel;
  raw.env = maze.env_name;
  for (EpisodeBuffer& e : episodes) {
    auto append = [](std::vector<float>& to, const std::vector<float>& from) {
      to.insert(to.end(), from.begin(), from.end());
    };
    append(raw.observations, e.obs);
    append(raw.actions, e.actions);
    append(raw.qpos, e.qpos);
    append(raw.qvel, e.qvel);
    raw.terminals.insert(raw.terminals.end(), e.terminals.begin(), e.terminals.end());
    e = EpisodeBuffer{};
  }
  return raw;
}

}  // namespace dfc::actor
