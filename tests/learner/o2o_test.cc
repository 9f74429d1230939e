// Tests learner/o2o.{h,cc}: an offline-to-online run's steps and alpha, from the config or the
// flags, and the line that says which one won.
#include "learner/o2o.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "learner/config.h"
#include "learner/presets.h"

namespace dfc::learner {
namespace {

using ::testing::HasSubstr;

TEST(O2oPlan, TheConfigGivesTheStepsUnlessAFlagDoes) {
  RunConfig cfg = DefaultRunConfig();
  cfg.set_o2o_offline_steps(700);
  cfg.set_online_steps(300);
  const O2oPlan from_config = PlanO2o(cfg, -1, -1);
  EXPECT_EQ(from_config.offline_steps, 700);
  EXPECT_EQ(from_config.online_steps, 300);
  EXPECT_THAT(from_config.Describe(), HasSubstr("700 offline steps (config o2o_offline_steps)"));
  EXPECT_THAT(from_config.Describe(), HasSubstr("300 online (config online_steps)"));

  const O2oPlan from_flags = PlanO2o(cfg, 50, 0);
  EXPECT_EQ(from_flags.offline_steps, 50);
  EXPECT_EQ(from_flags.online_steps, 0);
  EXPECT_THAT(from_flags.Describe(), HasSubstr("50 offline steps (--offline-steps)"));
  EXPECT_THAT(from_flags.Describe(), HasSubstr("0 online (--online-steps)"));
}

TEST(O2oPlan, OneAlphaForBothPhasesFromThePreset) {
  RunConfig cfg = DefaultRunConfig();
  ASSERT_TRUE(ApplyPreset(&cfg, "ogbench/humanoidmaze-medium-navigate").ok());
  EXPECT_DOUBLE_EQ(cfg.agent().alpha(), 30);  // the offline run's
  const O2oPlan plan = PlanO2o(cfg, -1, -1);
  EXPECT_DOUBLE_EQ(plan.alpha, 100);
  EXPECT_THAT(plan.Describe(),
              HasSubstr("alpha 100 in both phases (config o2o_alpha; presets "
                        "ogbench/humanoidmaze-medium-navigate; offline runs use 30)"));
  EXPECT_DOUBLE_EQ(O2oRunConfig(cfg).agent().alpha(), 100);
  // Idempotent: a resumed run's saved config.
  EXPECT_DOUBLE_EQ(O2oRunConfig(O2oRunConfig(cfg)).agent().alpha(), 100);
  EXPECT_EQ(plan.offline_steps, 1000000);
  EXPECT_EQ(plan.online_steps, 1000000);
}

TEST(O2oPlan, ZeroO2oAlphaKeepsTheAgentsAlpha) {
  RunConfig cfg = DefaultRunConfig();
  ASSERT_TRUE(ApplyOverride(&cfg, "alpha=7").ok());
  EXPECT_DOUBLE_EQ(PlanO2o(cfg, -1, -1).alpha, 7);
  EXPECT_DOUBLE_EQ(O2oRunConfig(cfg).agent().alpha(), 7);
  EXPECT_THAT(PlanO2o(cfg, -1, -1).Describe(), HasSubstr("alpha 7 in both phases (config "
                                                         "agent.alpha; o2o_alpha 0 keeps it)"));
  ASSERT_TRUE(ApplyOverride(&cfg, "o2o_alpha=70").ok());
  EXPECT_DOUBLE_EQ(O2oRunConfig(cfg).agent().alpha(), 70);
}

}  // namespace
}  // namespace dfc::learner
