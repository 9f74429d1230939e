// Tests deploy/cli/config_flags.{h,cc}: the order in which the flags build a RunConfig, in
// particular that a task preset sees the agent however the agent is named (--agent, --set
// agent=...), so its q_agg (FQL's ensemble aggregation) lands on FQL only, whatever the order of
// the flags.
#include "deploy/cli/config_flags.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dfc::deploy {
namespace {

using ::testing::HasSubstr;

learner::RunConfig Built(const ConfigFlags& f) {
  auto cfg = BuildRunConfig(f);
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return cfg.ok() ? *cfg : learner::RunConfig();
}

TEST(BuildRunConfig, APresetsQaggFollowsTheAgentHoweverItIsNamed) {
  ConfigFlags f;
  f.presets = {"ogbench/antmaze-large-navigate"};
  EXPECT_EQ(Built(f).agent().q_agg(), "mean");  // the default agent, dfc

  f.agent = "fql";
  EXPECT_EQ(Built(f).agent().q_agg(), "min");

  f.agent = "";
  f.sets = {"agent=fql"};  // applied after the presets, yet seen by them
  EXPECT_EQ(Built(f).agent().agent(), "fql");
  EXPECT_EQ(Built(f).agent().q_agg(), "min");

  f.agent = "fql";
  f.sets = {"agent=dc"};  // --set wins over --agent
  EXPECT_EQ(Built(f).agent().agent(), "dc");
  EXPECT_EQ(Built(f).agent().q_agg(), "mean");
}

TEST(BuildRunConfig, AnExplicitMinForASingleCriticAgentIsRefused) {
  ConfigFlags f;
  f.agent = "dfc";
  f.sets = {"q_agg=min"};
  auto cfg = BuildRunConfig(f);
  ASSERT_FALSE(cfg.ok());
  EXPECT_THAT(cfg.status().message(), HasSubstr("agent.q_agg = min with agent dfc"));
}

TEST(BuildRunConfig, TaskPresetsSetTheOfflineToOnlineFields) {
  ConfigFlags f;
  f.presets = {"d4rl/pen-cloned-v1"};
  const learner::RunConfig cfg = Built(f);
  EXPECT_EQ(cfg.steps(), 500000);
  EXPECT_EQ(cfg.o2o_offline_steps(), 1000000);
  EXPECT_DOUBLE_EQ(cfg.o2o_alpha(), 1000);
}

}  // namespace
}  // namespace dfc::deploy
