// The scripted maze experts and collectors: the noiseless oracle solves every task, the data has
// OGBench's layout and round-trips through our loader, collection is deterministic for a seed
// and any thread count, and our showcase data shows what it is for (both routes; a multimodal
// return on the risky shortcut).
#include "actor/experts/maze_collector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "actor/envs/registry.h"
#include "actor/experts/maze_oracle.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"
#include "tests/support/temp_dir.h"

namespace dfc::actor {
namespace {

using testing::ScopedTempDir;

// Runs the noiseless oracle on the task; returns the steps to success, or -1.
int StepsToGoal(const std::string& name, std::uint64_t seed, const std::vector<Cell>& blocked,
                double* episode_return = nullptr) {
  auto env = MakeMazeEnv(name);
  EXPECT_TRUE(env.ok()) << env.status().message();
  PointMazeEnv& e = **env;
  MazeOracle oracle(e.grid());
  oracle.SetGoal(e.maze().goal, blocked);
  float obs[2];
  e.Reset(seed, obs);
  double ret = 0;
  for (int t = 0; t < e.spec().max_episode_steps; ++t) {
    const auto d = oracle.Direction(e.xy());
    const float a[2] = {float(d[0]), float(d[1])};
    const StepResult r = e.Step(a, obs);
    ret += r.reward;
    if (r.terminated) {
      if (episode_return) *episode_return = ret;
      return t + 1;
    }
    if (r.truncated) return -1;
  }
  return -1;
}

TEST(MazeOracleTest, NoiselessExpertSolvesEveryTaskInTime) {
  for (const char* maze : {"medium", "large", "giant", "teleport"}) {
    for (int task = 1; task <= 5; ++task) {
      const std::string name = std::string("pointmaze-") + maze + "-navigate-singletask-task" +
                               std::to_string(task) + "-v0";
      // The teleport maze's expert walks around the teleporters (its "walk" route).
      const MazeSpec spec = *FindMazeSpec(name);
      const std::vector<Cell> blocked =
          spec.routes.empty() ? std::vector<Cell>{} : spec.routes[0].blocked;
      for (std::uint64_t seed : {0, 1, 2}) {
        const int steps = StepsToGoal(name, seed, blocked);
        EXPECT_GT(steps, 0) << name << " seed " << seed;
      }
    }
  }
  for (const char* name : {"pointmaze-tworoute-v0", "pointmaze-risky-v0"}) {
    const MazeSpec spec = *FindMazeSpec(name);
    for (const ExpertRoute& route : spec.routes) {
      EXPECT_GT(StepsToGoal(name, 0, route.blocked), 0) << name << " " << route.name;
    }
  }
}

TEST(MazeOracleTest, RoutesOfTheTwoRouteMazeAreEquallyLongAndDistinct) {
  const MazeSpec spec = *FindMazeSpec("pointmaze-tworoute-v0");
  const MazeGrid grid(*spec.map);
  MazeOracle left(grid), right(grid), free(grid);
  left.SetGoal(spec.goal, spec.routes[0].blocked);
  right.SetGoal(spec.goal, spec.routes[1].blocked);
  free.SetGoal(spec.goal);
  EXPECT_EQ(left.Distance(spec.start), 8);
  EXPECT_EQ(right.Distance(spec.start), 8);
  EXPECT_EQ(free.Distance(spec.start), 8);
  const auto start = grid.Center(spec.start);
  EXPECT_LT(left.Direction(start)[0], -0.99);  // heads left
  EXPECT_GT(right.Direction(start)[0], 0.99);  // heads right
}

TEST(MazeOracleTest, TiesFollowOgbenchNeighbourOrder) {
  // In the open 2x2 block of the medium maze, cell (1,1) reaches (2,2) through (1,2) or (2,1):
  // the order (i-1,j), (i,j-1), (i+1,j), (i,j+1) makes (2,1) (down) win over (1,2) (right).
  const MazeGrid grid(*tasks::FindMazeMap("medium"));
  MazeOracle oracle(grid);
  oracle.SetGoal({2, 2});
  const auto sub = oracle.Subgoal(grid.Center({1, 1}));
  EXPECT_DOUBLE_EQ(sub[0], grid.Center({2, 1})[0]);
  EXPECT_DOUBLE_EQ(sub[1], grid.Center({2, 1})[1]);
}

TEST(MazeCollectorTest, NavigateDataHasOgbenchLayoutAndRoundTrips) {
  const MazeSpec spec = *FindMazeSpec("pointmaze-medium-navigate-v0");
  CollectOptions o = DefaultCollectOptions(spec);
  EXPECT_EQ(o.episodes, 1000);
  EXPECT_EQ(o.episode_steps, 1001);
  o.episodes = 6;
  o.seed = 11;
  auto raw = CollectMazeData(spec, o);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  ASSERT_EQ(raw->rows(), 6 * 1001);
  int terminals = 0;
  for (std::int64_t i = 0; i < raw->rows(); ++i) terminals += raw->terminals[i];
  EXPECT_EQ(terminals, 6);
  EXPECT_EQ(raw->terminals[1000], 1);
  EXPECT_TRUE(raw->rewards.empty());  // relabelled from qpos at load, as OGBench
  for (float a : raw->actions) ASSERT_LE(std::abs(a), 1.0f);
  for (std::int64_t i = 0; i < raw->rows() * 2; ++i) ASSERT_EQ(raw->qpos[i], raw->observations[i]);

  ScopedTempDir dir;
  const std::string path = dir.path() + "/pointmaze-medium-navigate-v0.npz";
  ASSERT_TRUE(replay::SaveOgbenchNpz(path, *raw).ok());
  auto d = replay::LoadDataset(path, "pointmaze-medium-navigate-singletask-task1-v0");
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->format, "ogbench_npz");
  ASSERT_EQ(d->size(), 6 * 1000);
  double episode_ends = 0;
  for (std::int64_t i = 0; i < d->size(); ++i) {
    episode_ends += d->terminals[i];
    ASSERT_EQ(d->masks[i], d->rewards[i] == 0.0f ? 0.0f : 1.0f);
  }
  EXPECT_EQ(episode_ends, 6);
  // Transition i's next observation is stored row i + 1 of its episode.
  EXPECT_EQ(d->next_observations[0], raw->observations[2]);
}

TEST(MazeCollectorTest, NavigateGoalsAreReachedAndRedrawn) {
  // A navigate episode keeps going after a goal: over 1000 steps the expert reaches several
  // random goals, so the data covers the maze (OGBench's point: many goals, one task).
  const MazeSpec spec = *FindMazeSpec("pointmaze-medium-navigate-v0");
  CollectOptions o = DefaultCollectOptions(spec);
  o.episodes = 4;
  o.seed = 5;
  auto raw = CollectMazeData(spec, o);
  ASSERT_TRUE(raw.ok());
  const MazeGrid grid(*spec.map);
  std::set<std::pair<int, int>> visited;
  for (std::int64_t i = 0; i < raw->rows(); ++i) {
    const Cell c = grid.CellAt(raw->observations[2 * i], raw->observations[2 * i + 1]);
    ASSERT_TRUE(grid.Free(c));
    visited.insert({c.i, c.j});
  }
  EXPECT_GE(visited.size(), grid.FreeCells().size() * 3 / 4);
}

TEST(MazeCollectorTest, SameSeedSameDataForAnyThreadCount) {
  const MazeSpec spec = *FindMazeSpec("pointmaze-teleport-stitch-v0");
  CollectOptions o = DefaultCollectOptions(spec);
  EXPECT_EQ(o.episode_steps, 201);
  o.episodes = 8;
  o.seed = 3;
  o.threads = 1;
  auto one = CollectMazeData(spec, o);
  o.threads = 2;
  auto two = CollectMazeData(spec, o);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->observations, two->observations);
  EXPECT_EQ(one->actions, two->actions);
  o.seed = 4;
  auto other = CollectMazeData(spec, o);
  EXPECT_NE(one->observations, other->observations);
}

TEST(MazeCollectorTest, TeleportDataGoesThroughTheTeleporters) {
  const MazeSpec spec = *FindMazeSpec("pointmaze-teleport-navigate-v0");
  CollectOptions o = DefaultCollectOptions(spec);
  o.episodes = 10;
  auto raw = CollectMazeData(spec, o);
  ASSERT_TRUE(raw.ok());
  int jumps = 0;  // a step moves at most 0.2 * sqrt(2); a teleport moves cells
  for (std::int64_t i = 0; i + 1 < raw->rows(); ++i) {
    if (raw->terminals[i]) continue;
    const float* p = &raw->observations[2 * i];
    jumps += std::hypot(p[2] - p[0], p[3] - p[1]) > 1.0f;
  }
  EXPECT_GT(jumps, 0);
}

TEST(MazeCollectorTest, StitchGoalsAreFourCellsAway) {
  const MazeSpec spec = *FindMazeSpec("pointmaze-large-stitch-v0");
  const MazeGrid grid(*spec.map);
  CollectOptions o = DefaultCollectOptions(spec);
  o.episodes = 20;
  auto raw = CollectMazeData(spec, o);
  ASSERT_TRUE(raw.ok());
  // In 200 steps at 0.2 per step the point covers up to 40 units = 10 cells, but its one goal,
  // 4 cells away, is kept after arrival (no new goal, as OGBench's stitch): every episode ends
  // 4 BFS cells from where it started, give or take the cell boundary its noise straddles.
  for (int e = 0; e < o.episodes; ++e) {
    const float* first = &raw->observations[2 * (e * 201)];
    const float* last = &raw->observations[2 * (e * 201 + 200)];
    const auto dist = grid.Distances(grid.CellAt(first[0], first[1]));
    const int d = dist[grid.Index(grid.CellAt(last[0], last[1]))];
    EXPECT_GE(d, 3) << "episode " << e;
    EXPECT_LE(d, 5) << "episode " << e;
  }
}

TEST(MazeCollectorTest, TwoRouteDataTakesBothRoutes) {
  const MazeSpec spec = *FindMazeSpec("pointmaze-tworoute-v0");
  CollectOptions o = DefaultCollectOptions(spec);
  EXPECT_EQ(o.kind, DataKind::kTask);
  o.episodes = 40;
  o.seed = 1;
  auto raw = CollectMazeData(spec, o);
  ASSERT_TRUE(raw.ok());
  const MazeGrid grid(*spec.map);
  int left = 0, right = 0;
  for (int e = 0; e < o.episodes; ++e) {
    // Which side of the block did the episode pass? Look at the middle row (i = 3).
    int l = 0, r = 0;
    for (int t = 0; t < o.episode_steps; ++t) {
      const float* p = &raw->observations[2 * (e * o.episode_steps + t)];
      const Cell c = grid.CellAt(p[0], p[1]);
      if (c.i == 3 && c.j == 1) ++l;
      if (c.i == 3 && c.j == 5) ++r;
    }
    ASSERT_TRUE((l > 0) != (r > 0)) << "episode " << e << " took neither or both routes";
    (l > 0 ? left : right)++;
    EXPECT_EQ(l > 0 ? 0 : 1, TaskEpisodeRoute(spec, o.seed, e));
  }
  EXPECT_GE(left, 10);
  EXPECT_GE(right, 10);
}

TEST(MazeCollectorTest, RiskyShortcutReturnIsMultimodalAndTheDataStoresRewards) {
  const MazeSpec spec = *FindMazeSpec("pointmaze-risky-v0");
  CollectOptions o = DefaultCollectOptions(spec);
  o.episodes = 200;
  o.seed = 2;
  auto raw = CollectMazeData(spec, o);
  ASSERT_TRUE(raw.ok());
  ASSERT_EQ(raw->rewards.size(), static_cast<std::size_t>(raw->rows()));  // stored: random
  // Per shortcut episode: the number of penalties paid before the goal (rewards below -1).
  std::vector<int> hits_per_episode;
  double detour_min = 0, detour_max = -1e9;
  for (int e = 0; e < o.episodes; ++e) {
    int hits = 0;
    double ret = 0;
    for (int t = 0; t + 1 < o.episode_steps; ++t) {
      const float r = raw->rewards[e * o.episode_steps + t];
      hits += r < -1.0f;
      ret += r;
    }
    if (TaskEpisodeRoute(spec, o.seed, e) == 0) {
      hits_per_episode.push_back(hits);
    } else {
      EXPECT_EQ(hits, 0) << "the detour is safe";
      detour_min = std::min(detour_min, ret);
      detour_max = std::max(detour_max, ret);
    }
  }
  ASSERT_GE(hits_per_episode.size(), 70u);
  // Poisson-like with mean ~1.2: no penalty, one, and two or more all common. The return
  // (steps + 50 per hit) therefore has separate modes 50 apart.
  const double n = static_cast<double>(hits_per_episode.size());
  const double none = std::count(hits_per_episode.begin(), hits_per_episode.end(), 0) / n;
  const double one = std::count(hits_per_episode.begin(), hits_per_episode.end(), 1) / n;
  EXPECT_GT(none, 0.15);
  EXPECT_GT(one, 0.15);
  EXPECT_GT(1.0 - none - one, 0.1);
  // The detour's return is nearly deterministic (only the path length varies).
  EXPECT_LT(detour_max - detour_min, 60.0);

  // The file stores rewards and masks, and the loader uses them (no relabel rule for risky).
  ScopedTempDir dir;
  const std::string path = dir.path() + "/pointmaze-risky-v0.npz";
  ASSERT_TRUE(replay::SaveOgbenchNpz(path, *raw).ok());
  auto d = replay::LoadDataset(path, "pointmaze-risky-v0");
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->size(), o.episodes * (o.episode_steps - 1));
  EXPECT_EQ(d->rewards[0], raw->rewards[0]);
  double penalties = 0;
  for (float r : d->rewards) penalties += r < -1.0f;
  EXPECT_GT(penalties, 50);
}

// OGBench's commands.sh: 1M transitions of navigate data per maze, as 500 episodes of 2001 steps
// in the giant maze and 1000 of 1001 elsewhere; stitch is 5000 x 201 everywhere; ours 200 x 401.
TEST(MazeCollectorTest, DefaultSizesAreOgbenchsAndGiantNavigateIs500x2001) {
  struct Want {
    const char* name;
    DataKind kind;
    int episodes, steps;
  };
  for (const Want& w :
       {Want{"pointmaze-medium-navigate-v0", DataKind::kNavigate, 1000, 1001},
        Want{"pointmaze-giant-navigate-v0", DataKind::kNavigate, 500, 2001},
        Want{"pointmaze-giant-navigate-singletask-task4-v0", DataKind::kNavigate, 500, 2001},
        Want{"pointmaze-giant-stitch-v0", DataKind::kStitch, 5000, 201},
        Want{"pointmaze-teleport-navigate-v0", DataKind::kNavigate, 1000, 1001},
        Want{"pointmaze-risky-v0", DataKind::kTask, 200, 401}}) {
    auto spec = FindMazeSpec(w.name);
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    const CollectOptions o = DefaultCollectOptions(*spec);
    EXPECT_EQ(o.kind, w.kind) << w.name;
    EXPECT_EQ(o.episodes, w.episodes) << w.name;
    EXPECT_EQ(o.episode_steps, w.steps) << w.name;
  }
}

}  // namespace
}  // namespace dfc::actor
