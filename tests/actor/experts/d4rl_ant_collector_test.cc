// actor/experts/d4rl_ant_collector.h with the shipped walker: play starts at S, diverse anywhere;
// goals are the data map's G cells with D4RL's positive jitter; rewards are D4RL's relabelling
// against the evaluation goal; the file is D4RL's HDF5 and LoadDataset reads it with D4RL's
// conventions (time-limit rows dropped, antmaze rewards r - 1); the walker reaches its goals.
#include "actor/experts/d4rl_ant_collector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "actor/envs/maze_grid.h"
#include "actor/experts/walker.h"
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

TEST(D4rlAntCollectorTest, PlayStartsAtSDiverseAnywhereAndGoalsAreJitteredDataGoals) {
  const AntMazeSpec play = *FindAntMazeSpec("antmaze-medium-play-v2");
  const AntMazeSpec diverse = *FindAntMazeSpec("antmaze-medium-diverse-v2");
  EXPECT_FALSE(DefaultD4rlAntCollectOptions(play).diverse);
  EXPECT_TRUE(DefaultD4rlAntCollectOptions(diverse).diverse);
  EXPECT_EQ(DefaultD4rlAntCollectOptions(play).episodes *
                DefaultD4rlAntCollectOptions(play).episode_steps,
            1000000);
  const MazeGrid grid(*play.map);
  const std::set<std::pair<int, int>> data_goals = {{2, 6}, {5, 1}, {6, 5}};
  for (const AntMazeSpec* spec : {&play, &diverse}) {
    D4rlAntCollectOptions o = Small(*spec, 12);
    o.episode_steps = 20;
    std::vector<float> goals;
    auto raw = CollectD4rlAntMazeData(*spec, Walker(), o, &goals);
    ASSERT_TRUE(raw.ok()) << raw.status().message();
    ASSERT_EQ(raw->timeouts.size(), 12u * 20);
    ASSERT_EQ(goals.size(), 2 * raw->timeouts.size());
    std::set<std::pair<int, int>> starts;
    for (int e = 0; e < 12; ++e) {
      const float* first = &raw->observations[(e * 20) * 29];
      const Cell c = grid.CellAt(first[0], first[1]);
      starts.insert({c.i, c.j});
      if (!o.diverse) {
        EXPECT_LE(std::abs(first[0]), 0.1f + 1e-6f);  // S = (0, 0) plus the reset's noise
        EXPECT_LE(std::abs(first[1]), 0.1f + 1e-6f);
      }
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
    if (o.diverse) {
      EXPECT_GE(starts.size(), 6u);
    } else {
      EXPECT_EQ(starts.size(), 1u);
    }
  }
}

TEST(D4rlAntCollectorTest, TheWalkerReachesItsGoalsAndTheFileLoadsAsD4rls) {
  const AntMazeSpec spec = *FindAntMazeSpec("antmaze-umaze-v2");
  D4rlAntCollectOptions o = Small(spec, 4);
  o.episode_steps = 400;
  std::vector<float> goals;
  auto raw = CollectD4rlAntMazeData(spec, Walker(), o, &goals);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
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
  ASSERT_TRUE(SaveD4rlAntMaze(path, *raw, goals).ok());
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
