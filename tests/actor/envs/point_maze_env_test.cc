// PointMazeEnv against OGBench's published semantics (docs/tasks.md, "OGBench's point maze
// semantics") on our generated MJCF: geometry, motion, success / reward / termination, truncation,
// determinism, teleporters, the risky zone, and MuJoCo's refusal of a bad state.
#include "actor/envs/point_maze_env.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <set>
#include <string>

#include "actor/envs/maze_mjcf.h"
#include "actor/envs/registry.h"

namespace dfc::actor {
namespace {

std::unique_ptr<PointMazeEnv> Make(const std::string& name, MazeEnvOptions o = {}) {
  auto env = MakeMazeEnv(name, o);
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::move(env).value();
}

TEST(MazeModelTest, WallsAreBoxesExactlyWhereTheGridSays) {
  for (const char* maze : {"medium", "large", "giant", "teleport", "tworoute", "risky"}) {
    const tasks::MazeMap* map = tasks::FindMazeMap(maze);
    ASSERT_NE(map, nullptr) << maze;
    auto model = MazeModel(*map);
    ASSERT_TRUE(model.ok()) << model.status().message();
    const mjModel* m = model->get();
    std::set<std::pair<int, int>> walls_in_model;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_type[g] != mjGEOM_BOX) continue;
      // Static boxes: the body is the world, so geom_pos is the world position.
      EXPECT_EQ(m->geom_bodyid[g], 0);
      EXPECT_DOUBLE_EQ(m->geom_size[3 * g + 0], 2.0);
      EXPECT_DOUBLE_EQ(m->geom_size[3 * g + 1], 2.0);
      const double x = m->geom_pos[3 * g], y = m->geom_pos[3 * g + 1];
      const int j = static_cast<int>(std::lround((x + 4) / 4));
      const int i = static_cast<int>(std::lround((y + 4) / 4));
      EXPECT_DOUBLE_EQ(x, 4.0 * j - 4) << maze;
      EXPECT_DOUBLE_EQ(y, 4.0 * i - 4) << maze;
      walls_in_model.insert({i, j});
    }
    std::set<std::pair<int, int>> walls_in_grid;
    for (std::size_t i = 0; i < map->rows.size(); ++i) {
      for (std::size_t j = 0; j < map->rows[i].size(); ++j) {
        if (map->rows[i][j] == '#') walls_in_grid.insert({int(i), int(j)});
      }
    }
    EXPECT_EQ(walls_in_model, walls_in_grid) << maze;
    EXPECT_EQ(m->nq, 2);
    EXPECT_EQ(m->nv, 2);
  }
}

TEST(MazeSpecTest, OgbenchTaskCellsAndShowcaseTasks) {
  auto t1 = FindMazeSpec("pointmaze-medium-navigate-singletask-task1-v0");
  ASSERT_TRUE(t1.ok());
  EXPECT_EQ(t1->start.i, 1);
  EXPECT_EQ(t1->start.j, 1);
  EXPECT_EQ(t1->goal.i, 6);
  EXPECT_EQ(t1->goal.j, 6);
  EXPECT_EQ(t1->max_episode_steps, 1000);
  EXPECT_DOUBLE_EQ(t1->success_threshold, 1.0);
  auto giant4 = FindMazeSpec("pointmaze-giant-navigate-singletask-task4-v0");
  ASSERT_TRUE(giant4.ok());
  EXPECT_EQ(giant4->start.i, 8);
  EXPECT_EQ(giant4->start.j, 3);
  EXPECT_EQ(giant4->goal.i, 5);
  EXPECT_EQ(giant4->goal.j, 12);
  // A dataset name without a task is task1, as OGBench.
  auto dataset = FindMazeSpec("pointmaze-large-navigate-v0");
  ASSERT_TRUE(dataset.ok());
  EXPECT_EQ(dataset->goal.i, 7);
  EXPECT_EQ(dataset->goal.j, 10);
  EXPECT_TRUE(FindMazeSpec("pointmaze-teleport-stitch-v0")->teleporters.has_value());
  EXPECT_EQ(FindMazeSpec("pointmaze-tworoute-v0")->routes.size(), 2u);
  EXPECT_TRUE(FindMazeSpec("pointmaze-risky-v0")->risky.has_value());
  auto unknown = FindMazeSpec("pointmaze-huge-v0");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("pointmaze-tworoute-v0"), std::string::npos);
}

TEST(PointMazeEnvTest, ResetIsTheStartCellPlusUniformNoise) {
  auto env = Make("pointmaze-medium-navigate-singletask-task2-v0");  // start (6,1): x 0, y 20
  double min_x = 1e9, max_x = -1e9;
  for (int seed = 0; seed < 200; ++seed) {
    float obs[2];
    env->Reset(seed, obs);
    EXPECT_LE(std::abs(obs[0] - 0.0f), 1.0f);
    EXPECT_LE(std::abs(obs[1] - 20.0f), 1.0f);
    min_x = std::min<double>(min_x, obs[0]);
    max_x = std::max<double>(max_x, obs[0]);
  }
  EXPECT_LT(min_x, -0.9);  // the noise spans U(-1, 1)
  EXPECT_GT(max_x, 0.9);
}

TEST(PointMazeEnvTest, FreeMotionIsExactlyPointTwoTimesTheClippedAction) {
  auto env = Make("pointmaze-large-navigate-v0");
  float obs[2];
  env->Reset(3, obs);
  env->SetXy(8.0, 8.0);  // cell (3,3): free, with free cells around
  const float action[2] = {0.5f, -0.25f};
  env->Step(action, obs);
  EXPECT_NEAR(obs[0], 8.1, 1e-6);
  EXPECT_NEAR(obs[1], 7.95, 1e-6);
  const float big[2] = {7.0f, 0.0f};  // clipped to 1
  env->Step(big, obs);
  EXPECT_NEAR(obs[0], 8.3, 1e-6);
  float qvel[2];
  env->GetQvel(qvel);
  EXPECT_EQ(qvel[0], 0.0f);  // kinematic: no velocity carried over
}

TEST(PointMazeEnvTest, WallsStopThePoint) {
  auto env = Make("pointmaze-medium-navigate-v0");
  float obs[2];
  env->Reset(0, obs);
  env->SetXy(0.0, 0.0);  // cell (1,1); (1,0) to the left and (0,1) below are walls
  const float left[2] = {-1.0f, -1.0f};
  for (int t = 0; t < 60; ++t) env->Step(left, obs);
  // The wall faces are at x = -2 and y = -2; the sphere's radius is 0.5.
  EXPECT_GT(obs[0], -2.0 + kPointRadius - 0.1);
  EXPECT_GT(obs[1], -2.0 + kPointRadius - 0.1);
  EXPECT_LT(obs[0], -1.0);  // and it did move up to the wall
  EXPECT_LT(obs[1], -1.0);
}

TEST(PointMazeEnvTest, SuccessRewardAndTerminationAreJudgedBeforeTheStep) {
  auto env = Make("pointmaze-medium-navigate-singletask-task1-v0");  // goal (6,6): (20, 20)
  float obs[2];
  env->Reset(1, obs);
  env->SetXy(20.0 - 1.1, 20.0);  // 1.1 from the goal: not yet a success
  const float toward[2] = {1.0f, 0.0f};
  StepResult r = env->Step(toward, obs);  // moves to 0.9 from the goal
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.reward, -1.0f);
  EXPECT_FALSE(r.terminated);
  EXPECT_NEAR(obs[0], 20.0 - 0.9, 1e-6);
  r = env->Step(toward, obs);  // judged on the state 0.9 from the goal
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.reward, 0.0f);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
}

TEST(PointMazeEnvTest, TruncatesAtTheTimeLimitWithoutTerminating) {
  auto env = Make("pointmaze-medium-navigate-singletask-task1-v0");
  float obs[2];
  env->Reset(2, obs);
  const float still[2] = {0, 0};
  StepResult r;
  int steps = 0;
  do {
    r = env->Step(still, obs);
    ++steps;
    if (steps < 1000) {
      EXPECT_FALSE(r.truncated) << steps;
    }
  } while (!r.truncated && !r.terminated);
  EXPECT_EQ(steps, 1000);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.reward, -1.0f);
  EXPECT_DEATH(env->Step(still, obs), "Reset");
}

TEST(PointMazeEnvTest, CollectorModeKeepsGoingAtTheGoal) {
  MazeEnvOptions o;
  o.terminate_at_goal = false;
  o.max_episode_steps = 1001;
  auto env = Make("pointmaze-medium-navigate-v0", o);
  float obs[2];
  env->Reset(0, obs);
  env->SetXy(20.0, 20.0);
  const float still[2] = {0, 0};
  StepResult r = env->Step(still, obs);
  EXPECT_TRUE(r.success);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(env->spec().max_episode_steps, 1001);
}

TEST(PointMazeEnvTest, SameSeedAndActionsGiveTheSameEpisode) {
  auto a = Make("pointmaze-teleport-navigate-singletask-task2-v0");
  auto b = Make("pointmaze-teleport-navigate-singletask-task2-v0");
  float oa[2], ob[2];
  a->Reset(42, oa);
  b->Reset(42, ob);
  Rng actions(7);
  for (int t = 0; t < 300; ++t) {
    const float act[2] = {float(actions.Uniform(-1, 1)), float(actions.Uniform(-1, 1))};
    const StepResult ra = a->Step(act, oa), rb = b->Step(act, ob);
    ASSERT_EQ(oa[0], ob[0]) << t;
    ASSERT_EQ(oa[1], ob[1]) << t;
    ASSERT_EQ(ra.reward, rb.reward);
  }
  float oc[2];
  a->Reset(43, oc);
  b->Reset(42, ob);
  EXPECT_NE(oc[0], ob[0]);
}

TEST(PointMazeEnvTest, TeleporterSendsToEachOfItsThreeExits) {
  auto env = Make("pointmaze-teleport-navigate-v0");
  const Teleporters& tp = *env->maze().teleporters;
  ASSERT_EQ(tp.outbound.size(), 3u);
  std::set<std::pair<int, int>> exits;
  for (int seed = 0; seed < 60; ++seed) {
    float obs[2];
    env->Reset(seed, obs);
    // One step short of the inbound teleporter at (4, 6) = (20, 12), moving into its radius.
    env->SetXy(20.0 - 1.6, 12.0);
    const float toward[2] = {1.0f, 0.0f};
    env->Step(toward, obs);
    const Cell c = env->grid().CellAt(obs[0], obs[1]);
    exits.insert({c.i, c.j});
    const auto centre = env->grid().Center(c);
    EXPECT_FLOAT_EQ(obs[0], float(centre[0]));
    EXPECT_FLOAT_EQ(obs[1], float(centre[1]));
  }
  EXPECT_EQ(exits, (std::set<std::pair<int, int>>{{1, 7}, {6, 1}, {6, 10}}));
  EXPECT_EQ(env->teleports(), 60);
}

TEST(PointMazeEnvTest, RiskyCellsChargeTheirPenaltyAtTheirRate) {
  auto env = Make("pointmaze-risky-v0");
  const RiskyZone& zone = *env->maze().risky;
  int steps = 0, hits = 0;
  for (int seed = 0; seed < 50; ++seed) {
    float obs[2];
    env->Reset(seed, obs);
    for (int t = 0; t < 100; ++t) {
      env->SetXy(12.0, 0.0);  // cell (1,4): risky
      const float still[2] = {0, 0};
      const StepResult r = env->Step(still, obs);
      ++steps;
      if (r.reward < -1.0f) {
        EXPECT_FLOAT_EQ(r.reward, -1.0f - float(zone.penalty));
        ++hits;
      } else {
        EXPECT_EQ(r.reward, -1.0f);
      }
    }
  }
  // Binomial(5000, 0.02): mean 100, std 9.9; 5 std either side.
  EXPECT_NEAR(hits, steps * zone.probability, 50);
  // Outside the zone: never.
  float obs[2];
  env->Reset(0, obs);
  env->SetXy(0.0, 12.0);  // cell (4,1): the safe detour
  for (int t = 0; t < 200; ++t) {
    const float still[2] = {0, 0};
    EXPECT_EQ(env->Step(still, obs).reward, -1.0f);
  }
}

TEST(PointMazeEnvTest, ANonFiniteActionIsRefusedCountedAndTruncates) {
  auto env = Make("pointmaze-medium-navigate-v0");
  float obs[2];
  env->Reset(5, obs);
  const float before[2] = {obs[0], obs[1]};
  const float bad[2] = {std::nanf(""), 0.0f};
  const StepResult r = env->Step(bad, obs);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(env->simulator_warnings(), 1);
  EXPECT_EQ(obs[0], before[0]);  // the state is put back
  EXPECT_EQ(obs[1], before[1]);
  env->Reset(6, obs);  // and the env is usable again
  const float fine[2] = {0.1f, 0.1f};
  EXPECT_FALSE(env->Step(fine, obs).truncated);
}

}  // namespace
}  // namespace dfc::actor
