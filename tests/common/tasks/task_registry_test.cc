#include "common/tasks/task_registry.h"

#include <gtest/gtest.h>

#include "common/tasks/maze_maps.h"

namespace dfc::tasks {
namespace {

TEST(TaskRegistryTest, OgbenchPointmazeTasksHaveGoalCellsAndThreshold) {
  auto t = FindTask("pointmaze-medium-navigate-singletask-task1-v0");
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->family, Family::kOgbenchMaze);
  EXPECT_EQ(t->obs_dim, 2);
  EXPECT_EQ(t->action_dim, 2);
  ASSERT_TRUE(t->success.has_value());
  // medium task1 goal cell (6, 6): x = 4*6 - 4 = 20, y = 20.
  EXPECT_EQ(t->success->goal[0], 20.0);
  EXPECT_EQ(t->success->goal[1], 20.0);
  EXPECT_EQ(t->success->threshold, 1.0);
  const float at_goal[2] = {20.5f, 19.5f}, away[2] = {20.0f, 21.1f};
  EXPECT_TRUE(t->success->Success(at_goal));
  EXPECT_FALSE(t->success->Success(away));

  auto large3 = FindTask("antmaze-large-navigate-singletask-task3-v0");
  ASSERT_TRUE(large3.ok());
  EXPECT_EQ(large3->obs_dim, 29);
  EXPECT_EQ(large3->success->threshold, 0.5);
  EXPECT_EQ(large3->success->goal[0], 36.0);  // goal cell (1, 10)
  EXPECT_EQ(large3->success->goal[1], 0.0);
  // A dataset name without a task suffix takes task1's rule, as OGBench does.
  auto dataset_name = FindTask("pointmaze-giant-navigate-v0");
  ASSERT_TRUE(dataset_name.ok());
  EXPECT_EQ(dataset_name->success->goal[0], 52.0);  // giant task1 goal cell (10, 14)
  EXPECT_EQ(dataset_name->success->goal[1], 36.0);
}

TEST(TaskRegistryTest, D4rlAntmazeUsesItsConvention) {
  auto t = FindTask("antmaze-umaze-diverse-v2");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->family, Family::kD4rlAntmaze);
  EXPECT_EQ(t->max_episode_steps, 700);
  EXPECT_FALSE(t->success.has_value());
  EXPECT_EQ(FindTask("antmaze-large-play-v2")->max_episode_steps, 1000);
}

TEST(TaskRegistryTest, UnknownNameSaysWhatIsKnown) {
  auto t = FindTask("pointmaze-huge-navigate-v0");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("pointmaze-huge-navigate-v0"), std::string::npos);
  EXPECT_NE(t.status().message().find("pointmaze-medium-navigate-singletask-task1-v0"),
            std::string::npos);
}

TEST(TaskRegistryTest, EachRowReadsItsOwnExampleAndTheRuleMatchesItsClaim) {
  for (const TaskKind& kind : TaskKinds()) {
    auto t = FindTask(kind.example);
    ASSERT_TRUE(t.ok()) << kind.example << ": " << t.status().message();
    EXPECT_EQ(t->kind, &kind) << kind.example;
    EXPECT_EQ(t->success.has_value(), kind.relabel == Relabel::kMazeXySuccess) << kind.example;
    EXPECT_EQ(t->manip_success.has_value(), kind.relabel == Relabel::kManipSubtasks)
        << kind.example;
    EXPECT_EQ(kind.simulate, kind.not_simulated.empty()) << kind.example << ": say why not";
    EXPECT_EQ(kind.generate, kind.not_generated.empty()) << kind.example << ": say why not";
  }
}

TEST(TaskRegistryTest, NamesDfcOnlyLoadsAreKnownWithTheirFacts) {
  auto teleport = FindTask("antmaze-teleport-stitch-singletask-task2-v0");
  ASSERT_TRUE(teleport.ok()) << teleport.status().message();
  EXPECT_FALSE(teleport->kind->simulate);
  EXPECT_EQ(teleport->maze, "teleport");
  EXPECT_EQ(teleport->task, 2);
  EXPECT_EQ(teleport->data_kind, DataKind::kStitch);
  EXPECT_EQ(teleport->success->goal[0], 36.0);  // teleport task2 goal cell (7, 10)
  EXPECT_EQ(teleport->success->goal[1], 24.0);
  EXPECT_EQ(teleport->success->threshold, 0.5);
  auto v0 = FindTask("antmaze-umaze-diverse-v0");
  ASSERT_TRUE(v0.ok());
  EXPECT_FALSE(v0->kind->simulate);
  EXPECT_EQ(v0->family, Family::kD4rlAntmaze);
  EXPECT_EQ(v0->maze, "umaze");
  EXPECT_EQ(v0->max_episode_steps, 700);
  EXPECT_EQ(FindTask("antmaze-large-play-v2")->maze, "large");
  // A singletask name's data is its maze's dataset; the dataset names are goal-conditioned.
  EXPECT_EQ(FindTask("antmaze-large-navigate-singletask-task3-v0")->dataset_name,
            "antmaze-large-navigate-v0");
  EXPECT_EQ(FindTask("pointmaze-giant-stitch-singletask-v0")->dataset_name,
            "pointmaze-giant-stitch-v0");
  EXPECT_EQ(FindTask("antmaze-large-play-v2")->dataset_name, "antmaze-large-play-v2");
  EXPECT_TRUE(FindTask("antmaze-teleport-stitch-v0")->goal_conditioned);
  EXPECT_FALSE(FindTask("antmaze-teleport-stitch-singletask-v0")->goal_conditioned);
  EXPECT_FALSE(FindTask("pointmaze-tworoute-v0")->goal_conditioned);
  EXPECT_FALSE(FindTask("antmaze-large-play-v3").ok());
}

TEST(TaskRegistryTest, FindTaskForRefusesWithTheReasonAndTheCapableRows) {
  EXPECT_TRUE(FindTaskFor("ant-xy-v0", Capability::kSimulate).ok());
  auto teleport = FindTaskFor("antmaze-teleport-navigate-v0", Capability::kSimulate);
  ASSERT_FALSE(teleport.ok());
  const std::string& m = teleport.status().message();
  EXPECT_NE(m.find("antmaze-teleport-navigate-v0 is a task dfc knows but does not simulate"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("no teleporters"), std::string::npos) << m;
  // The ant mazes and ant-xy-v0 are among the tasks dfc simulates.
  for (const char* simulated : {"antmaze-large-navigate-singletask-task1-v0",
                                "antmaze-large-play-v2", "ant-xy-v0", "pointmaze-risky-v0"}) {
    EXPECT_NE(m.find(simulated), std::string::npos) << simulated << " in " << m;
  }
  // OGBench's cube-octuple is a name dfc does not know (dfc has cube-single .. quadruple).
  auto cube = FindTaskFor("cube-octuple-play-singletask-task1-v0", Capability::kSimulate);
  ASSERT_FALSE(cube.ok());
  EXPECT_NE(cube.status().message().find("unknown env 'cube-octuple-play-singletask-task1-v0'; "
                                         "the tasks dfc simulates:"),
            std::string::npos)
      << cube.status().message();
  EXPECT_NE(cube.status().message().find("ant-xy-v0"), std::string::npos);
  auto xy = FindTaskFor("ant-xy-v0", Capability::kGenerate);
  ASSERT_FALSE(xy.ok());
  EXPECT_NE(xy.status().message().find("has no offline data"), std::string::npos);
  EXPECT_EQ(xy.status().message().find("ant-xy-v0:"), std::string::npos)
      << "only the rows dfc generates data for are listed: " << xy.status().message();
}

TEST(MazeMapsTest, TaskCellsAreFreeAndMapsRectangular) {
  for (const char* name : {"medium", "large", "giant", "teleport"}) {
    const MazeMap* map = FindMazeMap(name);
    ASSERT_NE(map, nullptr) << name;
    for (const auto& row : map->rows) EXPECT_EQ(row.size(), map->rows[0].size()) << name;
    for (const MazeTask& task : map->tasks) {
      EXPECT_EQ(map->rows[task.init.i][task.init.j], '.') << name;
      EXPECT_EQ(map->rows[task.goal.i][task.goal.j], '.') << name;
    }
  }
  EXPECT_EQ(FindMazeMap("medium")->rows.size(), 8u);
  EXPECT_EQ(FindMazeMap("giant")->rows[0].size(), 16u);
}

}  // namespace
}  // namespace dfc::tasks
