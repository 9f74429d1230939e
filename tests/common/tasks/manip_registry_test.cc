// The registry's manipulation rows: OGBench's cube / scene / puzzle names, each with its scene's
// dims and episode length, its task (the number, else the family's default), its dataset (a
// singletask name's play / noisy file), its success rule, and the goal-conditioned refusal.
#include <gtest/gtest.h>

#include <string>

#include "common/tasks/goal_conditioned.h"
#include "common/tasks/task_registry.h"
#include "common/tasks/task_table.h"

namespace dfc::tasks {
namespace {

TaskInfo Must(const std::string& name) {
  StatusOr<TaskInfo> t = FindTask(name);
  EXPECT_TRUE(t.ok()) << name << ": " << t.status().message();
  return t.ok() ? *t : TaskInfo{};
}

TEST(ManipRegistryTest, EveryScenesNamesHaveItsDimsStepsAndDefaultTask) {
  struct Want {
    const char* scene;
    int obs, nq, nv, steps, default_task;
  };
  for (const Want& w :
       {Want{"cube-single", 28, 21, 20, 200, 2}, Want{"cube-double", 37, 28, 26, 500, 2},
        Want{"cube-triple", 46, 35, 32, 1000, 2}, Want{"cube-quadruple", 55, 42, 38, 1000, 2},
        Want{"scene", 40, 25, 24, 750, 2}, Want{"puzzle-3x3", 55, 23, 23, 500, 4},
        Want{"puzzle-4x4", 83, 30, 30, 500, 4}}) {
    for (const char* kind : {"play", "noisy"}) {
      const std::string stem = std::string(w.scene) + "-" + kind;
      const std::string dataset = stem + "-v0";
      for (const std::string& suffix :
           {std::string(), std::string("-singletask"), std::string("-singletask-task3")}) {
        const std::string name = stem + suffix + "-v0";
        SCOPED_TRACE(name);
        const TaskInfo t = Must(name);
        EXPECT_EQ(t.family, Family::kOgbenchManip);
        EXPECT_EQ(t.body, Body::kArm);
        EXPECT_EQ(t.kind->relabel, Relabel::kManipSubtasks);
        ASSERT_NE(t.manip, nullptr);
        EXPECT_EQ(t.manip, FindManipLayout(w.scene));
        EXPECT_TRUE(t.maze.empty());
        EXPECT_EQ(t.obs_dim, w.obs);
        EXPECT_EQ(t.action_dim, 5);
        EXPECT_EQ(t.qpos_dim, w.nq);
        EXPECT_EQ(t.qvel_dim, w.nv);
        EXPECT_EQ(t.max_episode_steps, w.steps);  // the singletask variants' are the same
        EXPECT_EQ(t.task, suffix == "-singletask-task3" ? 3 : w.default_task);
        EXPECT_EQ(t.data_kind, std::string(kind) == "noisy" ? DataKind::kNoisy : DataKind::kPlay);
        EXPECT_EQ(t.dataset_name, dataset);
        EXPECT_EQ(t.goal_conditioned, suffix.empty());
        ASSERT_TRUE(t.manip_success.has_value());
        EXPECT_EQ(t.manip_success->layout, t.manip);
        EXPECT_EQ(t.manip_success->task, &ManipTaskOf(*t.manip, t.task));
        EXPECT_FALSE(t.success.has_value());  // no maze rule
        for (Capability c : {Capability::kLoad, Capability::kSimulate, Capability::kGenerate}) {
          EXPECT_TRUE(t.kind->Can(c));
        }
      }
    }
  }
}

TEST(ManipRegistryTest, EveryTaskNumberSelectsItsRow) {
  for (int task = 1; task <= 5; ++task) {
    const TaskInfo t = Must("puzzle-4x4-noisy-singletask-task" + std::to_string(task) + "-v0");
    EXPECT_EQ(t.task, task);
    EXPECT_EQ(t.manip_success->task->name, "task" + std::to_string(task));
  }
  EXPECT_EQ(Must("scene-play-singletask-task4-v0").manip_success->task->name,
            "task4_put_in_drawer");
  EXPECT_EQ(Must("cube-double-play-singletask-v0").manip_success->task->name, "task2_double_pnp1");
}

TEST(ManipRegistryTest, NamesOgbenchDoesNotHaveOrDfcDoesNotBuildAreUnknown) {
  for (const char* name :
       {"cube-double-v0", "cube-double-singletask-task1-v0", "cube-octuple-play-v0",
        "puzzle-4x5-play-v0", "puzzle-4x6-noisy-singletask-v0", "scene-play-singletask-task6-v0",
        "scene-play-singletask-task0-v0", "visual-cube-single-play-v0", "cube-single-play-v1",
        "cube-single-stitch-v0", "scene-double-play-v0", "cube-single-play-oraclerep-v0"}) {
    const StatusOr<TaskInfo> t = FindTask(name);
    EXPECT_FALSE(t.ok()) << name;
    if (!t.ok()) {
      EXPECT_NE(t.status().message().find("unknown env '" + std::string(name) + "'"),
                std::string::npos);
      // The message lists the manipulation rows among the known ones.
      EXPECT_NE(t.status().message().find("cube-double-play-singletask-task1-v0"),
                std::string::npos);
    }
  }
}

TEST(ManipRegistryTest, GoalConditionedNamesAreRefusedWithTheirSingletaskVariants) {
  for (const char* name : {"cube-double-play-v0", "scene-noisy-v0", "puzzle-4x4-play-v0"}) {
    EXPECT_TRUE(IsGoalConditionedName(name)) << name;
  }
  for (const char* name : {"cube-double-play-singletask-v0", "scene-noisy-singletask-task5-v0"}) {
    EXPECT_FALSE(IsGoalConditionedName(name)) << name;
    EXPECT_TRUE(RefuseGoalConditioned(name, "train").ok()) << name;
  }
  const Status s = RefuseGoalConditioned("cube-double-play-v0", "train");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("dfc train does not take cube-double-play-v0"), std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("goal-conditioned"), std::string::npos) << s.message();
  for (int task = 1; task <= 5; ++task) {
    const std::string v = "cube-double-play-singletask-task" + std::to_string(task) + "-v0";
    EXPECT_NE(s.message().find(v), std::string::npos) << v << " in " << s.message();
    const TaskInfo t = Must(v);
    EXPECT_EQ(t.dataset_name, "cube-double-play-v0");  // the same data, relabelled
  }
}

TEST(ManipRegistryTest, TheTableGivesEveryScenesDimsStepsAndRule) {
  const std::string md = TaskTableMarkdown();
  EXPECT_NE(md.find("| 28, 37, 46, 55 / 5 | 200, 500, 1000, 1000 | each cube within 0.04 (3-D) "
                    "of its goal: r = satisfied subtasks - subtasks, mask = 1 - all satisfied |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 40 / 5 | 750 | the cube within 0.04 (3-D)"), std::string::npos) << md;
  EXPECT_NE(md.find("| 55, 83 / 5 | 500 | each button's state equal to the task's goal"),
            std::string::npos)
      << md;
  EXPECT_EQ(RelabelText(Must("scene-play-v0")),
            "the cube within 0.04 (3-D) of its goal, each button's state equal to its goal, the "
            "drawer and the window within 0.04 of theirs: r = satisfied subtasks - subtasks, mask "
            "= 1 - all satisfied");
}

}  // namespace
}  // namespace dfc::tasks
