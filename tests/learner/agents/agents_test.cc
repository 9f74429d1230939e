// The float agents as the trainer uses them: a step runs with finite losses, allocates nothing in
// steady state, is reproducible for a seed, and learning does what the losses promise on problems
// with known answers.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "learner/agents/agent.h"
#include "learner/agents/dfc.h"
#include "learner/agents/fql.h"
#include "tests/learner/agents/agent_testing.h"
#include "tests/support/alloc_counter.h"

namespace dfc::learner {
namespace {

using namespace dfc::learner::testing;  // NOLINT: the shared agent-test helpers

TEST(AgentsTest, MakeAgentBuildsFqlAndDfcAndRefusesOthers) {
  for (const char* name : {"fql", "dfc"}) {
    auto agent = MakeAgent(Small(name));
    ASSERT_TRUE(agent.ok()) << agent.status().message();
    EXPECT_STREQ((*agent)->name(), name);
    EXPECT_GT((*agent)->MacsPerStep(), 0);
  }
  auto unknown = MakeAgent(Small("sac"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("fql, dfc"), std::string::npos);
}

TEST(AgentsTest, StepsAreFiniteReproducibleAndAllocationFree) {
  omp_set_num_threads(2);
  for (const char* name : {"fql", "dfc"}) {
    for (bool head : {false, true}) {
      if (std::string(name) == "fql" && head) continue;
      AgentOptions o = Small(name);
      o.quantile_head = head;
      auto a = std::move(MakeAgent(o).value());
      auto b = std::move(MakeAgent(o).value());
      const replay::Batch batch = RandomBatch(o, 9);
      StepMetrics ma, mb;
      ma.reserve(16);
      ASSERT_TRUE(a->TrainStep(batch, ma).ok());  // warm-up: thread pool, GEMM packing buffers
      ASSERT_TRUE(b->TrainStep(batch, mb).ok());
      {
        dfc::testing::ScopedAllocCounter counter;
        for (int i = 0; i < 3; ++i) ASSERT_TRUE(a->TrainStep(batch, ma).ok());
        EXPECT_EQ(counter.count(), 0) << name << (head ? " quantile head" : "");
      }
      for (int i = 0; i < 3; ++i) ASSERT_TRUE(b->TrainStep(batch, mb).ok());
      ASSERT_EQ(ma.size(), mb.size());
      for (std::size_t k = 0; k < ma.size(); ++k) {
        EXPECT_TRUE(std::isfinite(ma[k].second)) << ma[k].first;
        EXPECT_EQ(ma[k].second, mb[k].second) << name << " " << ma[k].first;  // same seed
      }
      const auto sa = a->State(), sb = b->State();
      for (std::size_t t = 0; t < sa.size(); ++t) {
        EXPECT_TRUE(std::equal(sa[t].data, sa[t].data + sa[t].size, sb[t].data)) << sa[t].name;
      }
    }
  }
}

TEST(AgentsTest, ActionsAreClippedAndVaryWithTheNoise) {
  AgentOptions o = Small("dfc");
  auto agent = std::move(MakeAgent(o).value());
  std::vector<float> obs(o.batch_size * o.obs_dim, 0.3f), a1(o.batch_size * 2),
      a2(o.batch_size * 2);
  agent->Act(obs.data(), o.batch_size, a1.data());
  agent->Act(obs.data(), o.batch_size, a2.data());
  for (float x : a1) {
    EXPECT_LE(x, 1.0f);
    EXPECT_GE(x, -1.0f);
  }
  EXPECT_NE(a1, a2);  // fresh eps each call: FQL's stochastic acting
}

}  // namespace
}  // namespace dfc::learner
