// Tests learner/agents/agent_registry.h and agent_types.h: the one agent list. What it pins: each
// entry makes the agent of that name (so AgentTypes and kAgentKinds agree, entry by entry), an
// unknown name is refused naming every agent, the config's validation takes exactly the listed
// names, and `dfc trace` (WriteStepTrace) traces a covered agent and refuses SAC with the reason.
#include "learner/agents/agent_registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "learner/agents/agent.h"
#include "learner/config.h"
#include "learner/step_trace.h"
#include "tests/learner/agents/agent_testing.h"
#include "tests/support/temp_dir.h"

namespace dfc::learner {
namespace {

using ::testing::HasSubstr;

TEST(AgentRegistryTest, ListsTheFiveAgents) {
  EXPECT_EQ(AgentNames(), "fql, dfc, fc, dc, sac");
  EXPECT_EQ(ReferencedAgentNames(), "fql, dfc, fc, dc");
  EXPECT_EQ(FindAgentKind("td3"), nullptr);
  ASSERT_NE(FindAgentKind("sac"), nullptr);
  EXPECT_FALSE(FindAgentKind("sac")->no_reference.empty());
}

TEST(AgentRegistryTest, EachEntryMakesTheAgentOfItsName) {
  for (const AgentKind& kind : kAgentKinds) {
    AgentOptions o = testing::Small(std::string(kind.name).c_str());
    auto agent = MakeAgent(o);
    ASSERT_TRUE(agent.ok()) << kind.name << ": " << agent.status().message();
    EXPECT_EQ((*agent)->name(), kind.name);
  }
}

TEST(AgentRegistryTest, UnknownAgentIsRefusedNamingEveryAgent) {
  const auto agent = MakeAgent(testing::Small("td3"));
  ASSERT_FALSE(agent.ok());
  EXPECT_THAT(agent.status().message(), HasSubstr("unknown agent 'td3'"));
  EXPECT_THAT(agent.status().message(), HasSubstr(AgentNames()));
}

TEST(AgentRegistryTest, ValidationTakesExactlyTheListedNames) {
  for (const AgentKind& kind : kAgentKinds) {
    RunConfig c = DefaultRunConfig();
    c.mutable_agent()->set_agent(std::string(kind.name));
    c.mutable_agent()->set_q_agg("mean");  // (min is FQL's and SAC's only)
    EXPECT_TRUE(Validate(c).ok()) << kind.name << ": " << Validate(c).message();
  }
  RunConfig c = DefaultRunConfig();
  c.mutable_agent()->set_agent("td3");
  EXPECT_THAT(Validate(c).message(), HasSubstr("must be one of " + AgentNames()));
}

RunConfig TinyConfig(const char* agent) {
  RunConfig c = DefaultRunConfig();
  c.mutable_agent()->set_agent(agent);
  c.mutable_agent()->clear_hidden_dims();
  c.mutable_agent()->add_hidden_dims(8);
  c.mutable_agent()->set_batch_size(4);
  c.mutable_agent()->set_num_return_samples(3);
  c.mutable_agent()->set_flow_steps(2);
  c.mutable_agent()->set_q_agg("mean");
  return c;
}

TEST(AgentRegistryTest, TraceWritesACoveredAgentAndRefusesSacWithTheReason) {
  dfc::testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/fc.npz";
  const Status fc = WriteStepTrace(TinyConfig("fc"), {.warm_steps = 1}, path);
  ASSERT_TRUE(fc.ok()) << fc.message();
  EXPECT_TRUE(std::filesystem::exists(path));

  const std::string sac_path = dir.path() + "/sac.npz";
  const Status sac = WriteStepTrace(TinyConfig("sac"), {.warm_steps = 1}, sac_path);
  ASSERT_FALSE(sac.ok());
  EXPECT_THAT(sac.message(), HasSubstr("agent sac has no reference"));
  EXPECT_THAT(sac.message(), HasSubstr(std::string(FindAgentKind("sac")->no_reference)));
  EXPECT_THAT(sac.message(), HasSubstr("trace one of fql, dfc, fc, dc"));
  EXPECT_FALSE(std::filesystem::exists(sac_path));
}

}  // namespace
}  // namespace dfc::learner
