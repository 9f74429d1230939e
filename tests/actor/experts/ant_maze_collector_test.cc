// actor/experts/ant_maze_collector.h with the shipped walker: the data is a pure function of the
// seed (any thread count); it round-trips through OGBench's loader with its counts, masks and
// relabelled rewards; the torso stays in free cells; the oracle-driven walker reaches its goals
// (navigate draws new ones), and stitch episodes stay near their start; bad walkers and D4RL
// names are refused.
#include "actor/experts/ant_maze_collector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "actor/envs/maze_grid.h"
#include "actor/experts/walker.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"
#include "tests/support/shipped_walker.h"
#include "tests/support/temp_dir.h"

namespace dfc::actor {
namespace {

constexpr char kEnv[] = "antmaze-medium-navigate-v0";

const PolicyFile& Walker() { return testing::ShippedWalker(); }

AntCollectOptions Small(int episodes, int steps, int threads) {
  AntCollectOptions o;
  o.episodes = episodes;
  o.episode_steps = steps;
  o.threads = threads;
  o.seed = 7;
  return o;
}

TEST(AntMazeCollectorTest, TheDataIsAPureFunctionOfTheSeed) {
  const AntMazeSpec spec = *FindAntMazeSpec(kEnv);
  auto one = CollectAntMazeData(spec, Walker(), Small(4, 60, 1));
  auto two = CollectAntMazeData(spec, Walker(), Small(4, 60, 2));
  ASSERT_TRUE(one.ok() && two.ok()) << one.status().message();
  EXPECT_EQ(one->observations, two->observations);
  EXPECT_EQ(one->actions, two->actions);
  EXPECT_EQ(one->qpos, two->qpos);
  AntCollectOptions other = Small(4, 60, 1);
  other.seed = 8;
  EXPECT_NE(CollectAntMazeData(spec, Walker(), other)->observations, one->observations);
}

TEST(AntMazeCollectorTest, RoundTripsThroughTheLoaderAndStaysInFreeCells) {
  const AntMazeSpec spec = *FindAntMazeSpec(kEnv);
  constexpr int kEpisodes = 6, kSteps = 301;
  auto raw = CollectAntMazeData(spec, Walker(), Small(kEpisodes, kSteps, 2));
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  ASSERT_EQ(raw->rows(), kEpisodes * kSteps);
  testing::ScopedTempDir dir;
  const std::string path = dir.File("antmaze-medium-navigate-v0.npz");
  ASSERT_TRUE(replay::SaveOgbenchNpz(path, *raw).ok());
  // Relabelled for a singletask goal as OGBench's loader does: reward success - 1, mask 0 there.
  auto data = replay::LoadDataset(path, "antmaze-medium-navigate-singletask-task1-v0");
  ASSERT_TRUE(data.ok()) << data.status().message();
  EXPECT_EQ(data->size(), kEpisodes * (kSteps - 1));  // each episode's last row has no successor
  EXPECT_EQ(data->obs_dim, 29);
  EXPECT_EQ(data->action_dim, 8);
  EXPECT_EQ(data->qpos_dim, 15);
  for (std::int64_t i = 0; i < data->size(); ++i) {
    ASSERT_TRUE(data->rewards[i] == 0.0f || data->rewards[i] == -1.0f) << i;
    ASSERT_EQ(data->masks[i], data->rewards[i] == 0.0f ? 0.0f : 1.0f) << i;
    for (int d = 0; d < 8; ++d) ASSERT_LE(std::abs(data->actions[i * 8 + d]), 1.0f);
  }
  const MazeGrid grid(*spec.map);
  for (std::int64_t i = 0; i < raw->rows(); ++i) {
    const float* q = &raw->qpos[i * 15];
    ASSERT_TRUE(grid.Free(grid.CellAt(q[0], q[1])))
        << "row " << i << " at (" << q[0] << ", " << q[1] << ")";
  }
}

TEST(AntMazeCollectorTest, TheWalkerReachesItsGoalsAndStitchStaysLocal) {
  const AntMazeSpec spec = *FindAntMazeSpec(kEnv);
  const MazeGrid grid(*spec.map);
  // Navigate: in an episode of 1001 steps the ant crosses many cells (it reaches goals and heads
  // for new ones), where a policy that does not walk stays in its start cell, and one that
  // ignores the oracle runs into a wall. Some episodes end early in effect: the ant flips against
  // a wall and, as in OGBench, nothing resets it (docs/results.md, "The ant's walker"). So: most
  // episodes, not all.
  constexpr int kEpisodes = 8;
  auto nav = CollectAntMazeData(spec, Walker(), Small(kEpisodes, 1001, 2));
  ASSERT_TRUE(nav.ok());
  int crossing = 0;
  for (int e = 0; e < kEpisodes; ++e) {
    std::set<std::pair<int, int>> cells;
    for (int t = 0; t < 1001; ++t) {
      const float* q = &nav->qpos[(e * 1001 + t) * 15];
      const Cell c = grid.CellAt(q[0], q[1]);
      cells.insert({c.i, c.j});
    }
    crossing += cells.size() >= 8;
  }
  EXPECT_GE(crossing, 6) << "of " << kEpisodes << " episodes";
  // Stitch: one goal 4 BFS cells away, kept: every episode ends 3 to 5 cells from its start.
  const AntMazeSpec stitch = *FindAntMazeSpec("antmaze-medium-stitch-v0");
  AntCollectOptions o = DefaultAntCollectOptions(stitch);
  EXPECT_EQ(o.kind, DataKind::kStitch);
  EXPECT_EQ(o.episodes, 5000);
  EXPECT_EQ(o.episode_steps, 201);
  o.episodes = 8;
  o.threads = 2;
  auto raw = CollectAntMazeData(stitch, Walker(), o);
  ASSERT_TRUE(raw.ok());
  int arrived = 0;
  for (int e = 0; e < 8; ++e) {
    const float* first = &raw->qpos[(e * 201) * 15];
    const float* last = &raw->qpos[(e * 201 + 200) * 15];
    const auto dist = grid.Distances(grid.CellAt(first[0], first[1]));
    const int d = dist[grid.Index(grid.CellAt(last[0], last[1]))];
    EXPECT_LE(d, 5) << "episode " << e;
    arrived += d >= 3;
  }
  EXPECT_GE(arrived, 6);  // 20 s for 16 m: the walker gets there in most episodes
}

TEST(AntMazeCollectorTest, RefusesWhatItCannotCollect) {
  PolicyFile not_walker = Walker();
  not_walker.obs_dim = 31;
  auto bad = CollectAntMazeData(*FindAntMazeSpec(kEnv), not_walker, Small(1, 10, 1));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("29 inputs and 8 actions"), std::string::npos);
  auto d4rl =
      CollectAntMazeData(*FindAntMazeSpec("antmaze-medium-play-v2"), Walker(), Small(1, 10, 1));
  ASSERT_FALSE(d4rl.ok());
  EXPECT_NE(d4rl.status().message().find("is a D4RL task"), std::string::npos);
}

// OGBench's commands.sh: navigate 1000 x 1001 steps, giant navigate 500 x 2001 (1M steps either
// way), stitch 5000 x 201 in every maze; a kind asked for gets its own sizes, not the name's.
TEST(AntMazeCollectorTest, DefaultSizesAreOgbenchsAndGiantNavigateIs500x2001) {
  struct Want {
    const char* name;
    DataKind kind;
    int episodes, steps;
  };
  for (const Want& w :
       {Want{"antmaze-medium-navigate-v0", DataKind::kNavigate, 1000, 1001},
        Want{"antmaze-large-navigate-v0", DataKind::kNavigate, 1000, 1001},
        Want{"antmaze-giant-navigate-v0", DataKind::kNavigate, 500, 2001},
        Want{"antmaze-giant-navigate-singletask-task2-v0", DataKind::kNavigate, 500, 2001},
        Want{"antmaze-giant-stitch-v0", DataKind::kStitch, 5000, 201},
        Want{"antmaze-medium-stitch-v0", DataKind::kStitch, 5000, 201}}) {
    const AntCollectOptions o = DefaultAntCollectOptions(*FindAntMazeSpec(w.name));
    EXPECT_EQ(o.kind, w.kind) << w.name;
    EXPECT_EQ(o.episodes, w.episodes) << w.name;
    EXPECT_EQ(o.episode_steps, w.steps) << w.name;
  }
  const AntMazeSpec giant_stitch = *FindAntMazeSpec("antmaze-giant-stitch-v0");
  const AntCollectOptions nav = AntKindDefaults(giant_stitch, DataKind::kNavigate);
  EXPECT_EQ(nav.episodes, 500);
  EXPECT_EQ(nav.episode_steps, 2001);
  const AntMazeSpec medium = *FindAntMazeSpec(kEnv);
  const AntCollectOptions st = AntKindDefaults(medium, DataKind::kStitch);
  EXPECT_EQ(st.episodes, 5000);
  EXPECT_EQ(st.episode_steps, 201);
  // Left at 0, the steps follow the kind asked for: stitch in a navigate-named maze is 201.
  AntCollectOptions o = Small(2, 0, 1);
  o.kind = DataKind::kStitch;
  auto raw = CollectAntMazeData(medium, Walker(), o);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  EXPECT_EQ(raw->rows(), 2 * 201);
}

}  // namespace
}  // namespace dfc::actor
