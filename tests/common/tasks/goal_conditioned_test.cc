// common/tasks/goal_conditioned.h: which names are OGBench's goal-conditioned ones, and the
// refusal that eval / train / launch share names the five singletask variants.
#include "common/tasks/goal_conditioned.h"

#include <gtest/gtest.h>

#include "common/tasks/task_registry.h"

namespace dfc::tasks {
namespace {

TEST(GoalConditionedTest, OnlyOgbenchDatasetNamesWithoutSingletaskAreGoalConditioned) {
  for (const char* name : {"antmaze-medium-navigate-v0", "antmaze-large-stitch-v0",
                           "antmaze-giant-navigate-v0", "pointmaze-medium-navigate-v0",
                           "pointmaze-teleport-stitch-v0", "pointmaze-giant-navigate-v0"}) {
    EXPECT_TRUE(IsGoalConditionedName(name)) << name;
    EXPECT_TRUE(FindTask(name).ok()) << name;  // still a known (dataset) name
  }
  for (const char* name :
       {"antmaze-medium-navigate-singletask-v0", "antmaze-large-navigate-singletask-task3-v0",
        "pointmaze-medium-stitch-singletask-task5-v0", "antmaze-medium-play-v2", "antmaze-umaze-v2",
        "pointmaze-tworoute-v0", "pointmaze-risky-v0", "ant-xy-v0", "antmaze-medium-navigate-v1",
        "xantmaze-medium-navigate-v0"}) {
    EXPECT_FALSE(IsGoalConditionedName(name)) << name;
    EXPECT_TRUE(SingletaskVariants(name).empty()) << name;
    EXPECT_TRUE(RefuseGoalConditioned(name, "eval").ok()) << name;
  }
}

TEST(GoalConditionedTest, TheRefusalNamesTheFiveSingletaskVariants) {
  const Status s = RefuseGoalConditioned("antmaze-large-stitch-v0", "eval");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("dfc eval does not take antmaze-large-stitch-v0"), std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("goal-conditioned"), std::string::npos);
  const std::vector<std::string> variants = SingletaskVariants("antmaze-large-stitch-v0");
  ASSERT_EQ(variants.size(), 5u);
  for (int task = 1; task <= 5; ++task) {
    const std::string v = "antmaze-large-stitch-singletask-task" + std::to_string(task) + "-v0";
    EXPECT_EQ(variants[task - 1], v);
    EXPECT_NE(s.message().find(v), std::string::npos) << v;
    EXPECT_TRUE(FindTask(v).ok()) << v;  // each one a task dfc knows
  }
  EXPECT_EQ(SingletaskVariants("pointmaze-teleport-navigate-v0")[4],
            "pointmaze-teleport-navigate-singletask-task5-v0");
}

}  // namespace
}  // namespace dfc::tasks
