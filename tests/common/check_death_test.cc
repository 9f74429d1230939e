// Death tests of the main DFC_CHECKs: the preconditions whose violation is a bug in the caller,
// not an error of the world. Each must abort with a message that names the broken rule (and
// the values), never continue with a wrong shape or read past a buffer.
#include <gtest/gtest.h>

#include "common/batch.h"
#include "common/check.h"
#include "common/status.h"
#include "learner/agents/agent.h"
#include "learner/agents/flow_critic.h"
#include "learner/agents/main_critic.h"
#include "replay/table.h"
#include "tests/learner/agents/agent_testing.h"

namespace dfc {
namespace {

using learner::testing::Small;

TEST(CheckDeathTest, CheckPrintsTheConditionAndTheMessage) {
  EXPECT_DEATH(DFC_CHECK(1 + 1 == 3) << "arithmetic " << 42,
               "check failed: 1 \\+ 1 == 3: arithmetic 42");
}

TEST(CheckDeathTest, ValueOfAnErrorStatusOrAbortsWithItsMessage) {
  StatusOr<int> bad(Status::Error("the file is gone"));
  EXPECT_DEATH(static_cast<void>(bad.value()), "the file is gone");
}

TEST(CheckDeathTest, StatusOrFromAnOkStatusAborts) {
  EXPECT_DEATH(StatusOr<int>{Status::Ok()}, "StatusOr built from an ok Status");
}

TEST(CheckDeathTest, ABatchNeedsRows) { EXPECT_DEATH(MakeBatch(0, 3, 2), "batch needs rows"); }

TEST(CheckDeathTest, SamplingAnEmptyTableAborts) {
  replay::ReplayTable table({.obs_dim = 2, .action_dim = 2, .capacity = 8});
  Batch batch = table.MakeBatch(4);
  Rng rng(1);
  EXPECT_DEATH(table.Sample(rng, batch), "Sample from an empty replay table");
}

TEST(CheckDeathTest, AnAgentRefusesABatchOfAnotherSize) {
  for (const char* name : {"fql", "dfc", "fc", "dc"}) {
    learner::AgentOptions o = Small(name);
    o.batch_size = 8;
    auto agent = learner::MakeAgent(o);
    ASSERT_TRUE(agent.ok());
    Batch batch = MakeBatch(4, o.obs_dim, o.action_dim);
    learner::StepMetrics metrics;
    EXPECT_DEATH(static_cast<void>((*agent)->TrainStep(batch, metrics)),
                 "batch of 4 rows, agent built for 8")
        << name;
  }
}

TEST(CheckDeathTest, PartsRefuseThePhasesTheyWereBuiltWithout) {
  learner::AgentOptions o = Small("dfc");
  o.batch_size = 4;
  Batch batch = MakeBatch(4, o.obs_dim, o.action_dim);
  const learner::BatchView<float> view = learner::View(batch);
  Rng rng(2);
  double scale = 0;
  learner::FlowCritic<float> flow(o, /*actor_gradient=*/false);
  EXPECT_DEATH(flow.QGradient(view.observations, view.actions, rng, &scale),
               "without its actor-gradient buffers");
  learner::MainCritic<float> main(o, /*with_target=*/false);
  EXPECT_DEATH(main.BellmanSamples(view, view.actions, rng), "without its target");
}

}  // namespace
}  // namespace dfc
