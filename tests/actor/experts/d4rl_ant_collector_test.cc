// actor/experts/d4rl_ant_collector.h with the shipped walker: every name but antmaze-umaze-v2
// starts multistart (random non-G free cell, centre + U(0, 1)); goals are the data map's G cells
// with D4RL's positive jitter; episodes are 1001 steps and infos/qpos is the after-step state;
// the walker follows D4RL's waypoints, their noise redrawn every step; the data is a pure function
// of the seed; rewards are D4RL's relabelling against the evaluation goal; the file is D4RL's HDF5
// and LoadDataset reads it with D4RL's conventions (time-limit rows dropped, antmaze rewards
// r - 1); the walker reaches its goals.
#include "actor/experts/d4rl_ant_collector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "actor/envs/maze_grid.h"
#include "actor/experts/d4rl_waypoints.h"
#include "actor/experts/walker.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/load.h"
#include "tests/support/shipped_walker.h"
#include "tests/support/temp_dir.h"

namespace dfc::actor {
namespace {

const PolicyFile& Walker() { return testing::ShippedWalker(); }

D4rlAntCollectOptions Small(const AntMazeSpec& spec, int episodes) {
  D4rlAntCollectOptions o = DefaultD4rlAntCollectOptions(spec);
  o.episodes = episodes;
  o.threads = 2;
  o.seed = 5;
  return o;
}

TEST(D4rlAntCollectorTest, MultistartForEveryNameButUmazeAndEpisodesOf1001Steps) {
  EXPECT_FALSE(DefaultD4rlAntCollectOptions(*FindAntMazeSpec("antmaze-umaze-v2")).multistart);
  for (const char* name :
       {"antmaze-umaze-diverse-v2", "antmaze-medium-play-v2", "antmaze-medium-diverse-v2",
        "antmaze-large-play-v2", "antmaze-large-diverse-v2"}) {
    const D4rlAntCollectOptions o = DefaultD4rlAntCollectOptions(*FindAntMazeSpec(name));
    EXPECT_TRUE(o.multistart) << name;         // D4RL's v2 files: multistart_True
    EXPECT_EQ(o.episode_steps, 1001) << name;  // ts = 0 .. 1000, D4RL's ts >= 1000 timeout
    EXPECT_EQ(o.episodes, 1000) << name;
  }
}

// Play data starts as D4RL's multistart reset does: a random free cell that is not a G cell, at
// its centre plus U(0, 1) per coordinate, replacing the reset noise's xy. Per coordinate over
// 400 starts (two mazes x 200): the offset lies in [0, 1]; its mean is 0.5 +- 0.05 (sd of the
// mean 0.0144: 3.5 sd) and its variance 1/12 +- 0.015 (sd 0.0037: 4 sd). Noise added to the
// reset's U(-0.1, 0.1) would leave [0, 1] about 1% of the time, so in some of the 800 offsets.
TEST(D4rlAntCollectorTest, PlayStartsInManyCellsNeverAGCellAtTheCentrePlusUniform) {
  constexpr int kEpisodes = 200, kSteps = 2;
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  int n = 0;
  for (const auto& [name, min_cells] :
       {std::pair<const char*, std::size_t>{"antmaze-medium-play-v2", 20},
        {"antmaze-large-play-v2", 30}}) {
    SCOPED_TRACE(name);
    const AntMazeSpec spec = *FindAntMazeSpec(name);
    const MazeGrid grid(*spec.map);
    const std::vector<Cell> g_cells = D4rlDataGoalCells(spec.map->name);
    D4rlAntCollectOptions o = Small(spec, kEpisodes);
    o.episode_steps = kSteps;
    auto raw = CollectD4rlAntMazeData(spec, Walker(), o);
    ASSERT_TRUE(raw.ok()) << raw.status().message();
    std::set<std::pair<int, int>> starts;
    for (int e = 0; e < kEpisodes; ++e) {
      const float* first = &raw->observations[(e * kSteps) * 29];
      const Cell c = grid.CellAt(first[0], first[1]);
      ASSERT_TRUE(grid.Free(c));
      for (const Cell g : g_cells) {
        ASSERT_FALSE(c.i == g.i && c.j == g.j)
            << "episode " << e << " starts in G cell (" << g.i << "," << g.j << ")";
      }
      starts.insert({c.i, c.j});
      const auto centre = grid.Center(c);
      for (int d = 0; d < 2; ++d) {
        const double off = first[d] - centre[d];
        ASSERT_GE(off, 0.0) << "episode " << e;
        ASSERT_LE(off, 1.0) << "episode " << e;
        sum[d] += off;
        sq[d] += off * off;
      }
      ++n;
    }
    EXPECT_GE(starts.size(), min_cells);  // of medium's 23 / large's 47 cells
  }
  for (int d = 0; d < 2; ++d) {
    const double mean = sum[d] / n, var = sq[d] / n - mean * mean;
    EXPECT_NEAR(mean, 0.5, 0.05) << d;
    EXPECT_NEAR(var, 1.0 / 12, 0.015) << d;
  }
  // antmaze-umaze-v2 alone starts at S (1,1) = (0, 0) with the reset's noise.
  const AntMazeSpec umaze = *FindAntMazeSpec("antmaze-umaze-v2");
  D4rlAntCollectOptions o = Small(umaze, 20);
  o.episode_steps = kSteps;
  auto raw = CollectD4rlAntMazeData(umaze, Walker(), o);
  ASSERT_TRUE(raw.ok());
  for (int e = 0; e < 20; ++e) {
    EXPECT_LE(std::abs(raw->observations[(e * kSteps) * 29]), 0.1f + 1e-6f);
    EXPECT_LE(std::abs(raw->observations[(e * kSteps) * 29 + 1]), 0.1f + 1e-6f);
  }
}

TEST(D4rlAntCollectorTest, GoalsAreJitteredDataGoalsAndTheDataIsAPureFunctionOfTheSeed) {
  const AntMazeSpec spec = *FindAntMazeSpec("antmaze-medium-diverse-v2");
  const MazeGrid grid(*spec.map);
  const std::set<std::pair<int, int>> data_goals = {{2, 6}, {5, 1}, {6, 5}};
  D4rlAntCollectOptions o = Small(spec, 12);
  o.episode_steps = 20;
  std::vector<float> goals;
  auto raw = CollectD4rlAntMazeData(spec, Walker(), o, &goals);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  ASSERT_EQ(raw->timeouts.size(), 12u * 20);
  ASSERT_EQ(goals.size(), 2 * raw->timeouts.size());
  for (int e = 0; e < 12; ++e) {
    EXPECT_EQ(raw->timeouts[e * 20 + 19], 1.0f);
    const float gx = goals[2 * (e * 20)], gy = goals[2 * (e * 20) + 1];
    const Cell g = grid.CellAt(gx, gy);
    ASSERT_TRUE(data_goals.count({g.i, g.j})) << "goal at (" << gx << ", " << gy << ")";
    const auto centre = grid.Center(g);
    EXPECT_GE(gx - centre[0], 0.0);  // U(0, 1) + U(0, 0.5): positive, at most 1.5
    EXPECT_LE(gx - centre[0], 1.5);
    EXPECT_GE(gy - centre[1], 0.0);
    EXPECT_LE(gy - centre[1], 1.5);
  }
  D4rlAntCollectOptions one = o;
  one.threads = 1;
  auto again = CollectD4rlAntMazeData(spec, Walker(), one);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->observations, raw->observations);
  EXPECT_EQ(again->actions, raw->actions);
  EXPECT_EQ(again->qpos, raw->qpos);
  D4rlAntCollectOptions other = o;
  other.seed = 6;
  EXPECT_NE(CollectD4rlAntMazeData(spec, Walker(), other)->observations, raw->observations);
}

// D4RL's episodes are rows ts = 0 .. 1000 with the timeout on the last, and infos/qpos /
// infos/qvel hold the state after each row's action: the next row's observation inside an
// episode, not the next episode's reset at its end.
TEST(D4rlAntCollectorTest, EpisodesAre1001StepsAndInfosQposIsTheStateAfterTheStep) {
  const AntMazeSpec spec = *FindAntMazeSpec("antmaze-umaze-v2");
  D4rlAntCollectOptions o = Small(spec, 2);
  auto raw = CollectD4rlAntMazeData(spec, Walker(), o);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  ASSERT_EQ(raw->timeouts.size(), 2u * 1001);
  for (std::size_t t = 0; t < raw->timeouts.size(); ++t) {
    ASSERT_EQ(raw->timeouts[t], t == 1000 || t == 2001 ? 1.0f : 0.0f) << t;
  }
  for (std::size_t t = 0; t + 1 < raw->timeouts.size(); ++t) {
    const float* next = &raw->observations[(t + 1) * 29];
    const float* q = &raw->qpos[t * 15];
    const float* v = &raw->qvel[t * 14];
    if (t == 1000) {  // the last row of episode 0: its own after-state, not episode 1's reset
      EXPECT_GT(std::hypot(q[0] - next[0], q[1] - next[1]), 0.5);
      continue;
    }
    for (int k = 0; k < 15; ++k) ASSERT_EQ(q[k], next[k]) << "row " << t << " qpos " << k;
    for (int k = 0; k < 14; ++k) ASSERT_EQ(v[k], next[15 + k]) << "row " << t << " qvel " << k;
  }
}

// The walker is steered by D4RL's waypoints (d4rl_waypoints.h): every row's waypoint is the one
// D4RL's controller gives for that row's xy and goal, the U(0, 1) offset is drawn anew at every
// step (no two consecutive rows share one; its variance within an episode of at least 100
// offsets, 50 rows, is 1/12 +- 0.03, sd at most 0.0075: 4 sd; over all rows, more than 1000
// offsets, mean 0.5 +- 0.03 and variance 1/12 +- 0.01: at least 3.3 and 4 sd), and near the goal
// it is the goal's xy.
TEST(D4rlAntCollectorTest, TheWaypointIsD4rlsAndItsNoiseIsRedrawnEveryStep) {
  const AntMazeSpec spec = *FindAntMazeSpec("antmaze-medium-play-v2");
  const MazeGrid grid(*spec.map);
  constexpr int kEpisodes = 8, kSteps = 200;
  D4rlAntCollectOptions o = Small(spec, kEpisodes);
  o.episode_steps = kSteps;
  std::vector<float> goals, waypoints;
  auto raw = CollectD4rlAntMazeData(spec, Walker(), o, &goals, &waypoints);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  ASSERT_EQ(waypoints.size(), 2u * kEpisodes * kSteps);
  D4rlWaypoints d4rl(grid);
  int measured = 0, all = 0;
  double all_sum = 0, all_sq = 0;
  for (int e = 0; e < kEpisodes; ++e) {
    SCOPED_TRACE("episode " + std::to_string(e));
    d4rl.SetGoal({goals[2 * e * kSteps], goals[2 * e * kSteps + 1]});
    double sum = 0, sq = 0;
    int noisy = 0, repeats = 0;
    for (int t = 0; t < kSteps; ++t) {
      const std::size_t r = static_cast<std::size_t>(e * kSteps + t);
      const float* obs = &raw->observations[r * 29];
      const float wx = waypoints[2 * r], wy = waypoints[2 * r + 1];
      const Cell next = d4rl.NextCell(d4rl.CellOf({obs[0], obs[1]}));
      if (next.i == d4rl.target().i && next.j == d4rl.target().j) {
        ASSERT_EQ(wx, goals[2 * r]);
        ASSERT_EQ(wy, goals[2 * r + 1]);
        continue;
      }
      const auto centre = grid.Center(next);
      const double ox = wx - centre[0], oy = wy - centre[1];
      ASSERT_GE(ox, 0.0) << "row " << t;
      ASSERT_LE(ox, 1.0) << "row " << t;
      ASSERT_GE(oy, 0.0) << "row " << t;
      ASSERT_LE(oy, 1.0) << "row " << t;
      if (t > 0 && waypoints[2 * r - 2] == wx && waypoints[2 * r - 1] == wy) ++repeats;
      sum += ox + oy;
      sq += ox * ox + oy * oy;
      noisy += 2;
    }
    EXPECT_EQ(repeats, 0);
    all += noisy;
    all_sum += sum;
    all_sq += sq;
    if (noisy < 100) continue;  // at the goal soon: from beside it the waypoint is the goal
    ++measured;
    const double mean = sum / noisy;
    EXPECT_NEAR(sq / noisy - mean * mean, 1.0 / 12, 0.03) << noisy << " offsets";
  }
  EXPECT_GE(measured, 4);
  ASSERT_GT(all, 1000);
  const double mean = all_sum / all;
  EXPECT_NEAR(mean, 0.5, 0.03) << all << " offsets";
  EXPECT_NEAR(all_sq / all - mean * mean, 1.0 / 12, 0.01);
}

TEST(D4rlAntCollectorTest, TheWalkerReachesItsGoalsAndTheFileLoadsAsD4rls) {
  const AntMazeSpec spec = *FindAntMazeSpec("antmaze-umaze-v2");
  D4rlAntCollectOptions o = Small(spec, 4);
  o.episode_steps = 400;
  std::vector<float> goals, waypoints;
  auto raw = CollectD4rlAntMazeData(spec, Walker(), o, &goals, &waypoints);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  // From D4RL's goal cell and the cells beside it the walker heads for the goal's xy itself.
  const MazeGrid grid(*spec.map);
  D4rlWaypoints d4rl(grid);
  int toward_goal = 0;
  for (std::size_t r = 0; r < raw->timeouts.size(); ++r) {
    d4rl.SetGoal({goals[2 * r], goals[2 * r + 1]});
    const float* obs = &raw->observations[r * 29];
    const Cell next = d4rl.NextCell(d4rl.CellOf({obs[0], obs[1]}));
    if (next.i != 3 || next.j != 1) continue;  // G (3,1), the target
    ASSERT_EQ(waypoints[2 * r], goals[2 * r]) << "row " << r;
    ASSERT_EQ(waypoints[2 * r + 1], goals[2 * r + 1]) << "row " << r;
    ++toward_goal;
  }
  EXPECT_GT(toward_goal, 100);  // 4 episodes that end at the goal
  // umaze: S (1,1) to G (3,1) is 16 m of corridor; in 40 s the steered walker gets there and
  // stays (D4RL's episodes do not end at the goal), so the relabelled rewards are runs of 1s.
  int reached = 0;
  for (int e = 0; e < 4; ++e) {
    double closest = 1e9;
    for (int t = 0; t < 400; ++t) {
      const float* obs = &raw->observations[(e * 400 + t) * 29];
      closest = std::min<double>(closest, std::hypot(obs[0] - goals[2 * (e * 400 + t)],
                                                     obs[1] - goals[2 * (e * 400 + t) + 1]));
    }
    reached += closest <= 0.5;
  }
  EXPECT_GE(reached, 3);
  double ones = 0;
  for (float r : raw->rewards) ones += r;
  EXPECT_GT(ones, 20);  // the evaluation goal is umaze's one data goal, jittered
  EXPECT_EQ(raw->rewards, raw->terminals);
  EXPECT_EQ(raw->rewards.back(), 0.0f);

  testing::ScopedTempDir dir;
  const std::string path = dir.File("antmaze-umaze-v2.hdf5");
  replay::D4rlWriteOptions with_goals;
  with_goals.extra_infos["goal"] = goals;
  ASSERT_TRUE(replay::SaveD4rlHdf5(*raw, path, with_goals).ok());
  auto data = replay::LoadDataset(path, "antmaze-umaze-v2");
  ASSERT_TRUE(data.ok()) << data.status().message();
  EXPECT_EQ(data->format, "d4rl_hdf5");
  EXPECT_EQ(data->size(), 4 * 399);  // each episode's time-limit row is dropped (qlearning_dataset)
  EXPECT_EQ(data->qpos_dim, 15);
  double zeros = 0;
  for (std::int64_t i = 0; i < data->size(); ++i) {
    ASSERT_TRUE(data->rewards[i] == 0.0f || data->rewards[i] == -1.0f);  // FQL's r - 1
    zeros += data->rewards[i] == 0.0f;
  }
  EXPECT_GT(zeros, 20);
}

TEST(D4rlAntCollectorTest, RefusesOgbenchNames) {
  auto r = CollectD4rlAntMazeData(*FindAntMazeSpec("antmaze-medium-navigate-v0"), Walker(), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("OGBench task"), std::string::npos);
}

}  // namespace
}  // namespace dfc::actor
