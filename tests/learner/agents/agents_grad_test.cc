// Finite-difference checks (double precision, tiny networks) of every loss of FQL and DFC with
// respect to the parameters it trains, through the agents' own code paths: the critic losses, the
// flow-matching losses, the quantile Huber loss through the main critic, and the actor's loss
// through the frozen critic into the one-step policy (clip, sum over the M samples included).
// Each evaluation restores the agent's RNG, so the noise is identical across evaluations.
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "learner/agents/dfc.h"
#include "learner/agents/fql.h"
#include "tests/learner/agents/agent_testing.h"

namespace dfc::learner {
namespace {

using namespace dfc::learner::testing;  // NOLINT: the shared agent-test helpers

TEST(AgentsGradTest, FqlCriticBcFlowAndActorLosses) {
  for (bool q_min : {false, true}) {
    AgentOptions o = Tiny("fql");
    o.q_agg_min = q_min;
    FqlAgent<double> agent(o);
    const DoubleBatch data = RandomDoubleBatch(o);
    const Rng saved = agent.rng();
    StepMetrics m;
    auto run = [&](const char* metric) {
      return [&, metric] {
        agent.rng() = saved;
        EXPECT_TRUE(agent.ComputeGradients(data.view(o.batch_size), m).ok());
        return Metric(m, metric);
      };
    };
    ExpectGradient(agent.critic(0), run("critic_loss"), kSmooth, "FQL critic 0");
    ExpectGradient(agent.critic(1), run("critic_loss"), kSmooth, "FQL critic 1");
    ExpectGradient(agent.actor().bc_flow(), run("bc_flow_loss"), kSmooth, "FQL BC flow");
    ExpectGradient(agent.actor().one_step(), run("actor_loss"), kPiecewise,
                   "FQL actor through the critics");
  }
}

TEST(AgentsGradTest, DfcFlowCriticMainCriticAndActorLosses) {
  for (bool head : {false, true}) {
    const AgentOptions o = Tiny("dfc", head);
    DfcAgent<double> agent(o);
    const DoubleBatch data = RandomDoubleBatch(o);
    const auto batch = data.view(o.batch_size);
    StepMetrics m;
    agent.BellmanSamples(batch, m);  // fixes z~ for the critic checks
    const Rng saved = agent.rng();
    ExpectGradient(
        agent.flow_critic(),
        [&] {
          agent.rng() = saved;
          return agent.FlowCriticGradients(batch);
        },
        kSmooth, "DFC flow critic (flow matching)");
    double mean;
    ExpectGradient(
        agent.main_critic(),
        [&] {
          agent.rng() = saved;
          return agent.MainCriticGradients(batch, &mean);
        },
        kPiecewise, head ? "DFC quantile head" : "DFC noise critic (sorted)");
    // The actor phase uses the xi of the last main-critic phase; fix it, then vary the policy.
    agent.rng() = saved;
    agent.MainCriticGradients(batch, &mean);
    const Rng actor_saved = agent.rng();
    ExpectGradient(
        agent.actor().one_step(),
        [&] {
          agent.rng() = actor_saved;
          m.clear();
          return agent.ActorGradients(batch, m);
        },
        kPiecewise, "DFC actor through the main critic");
    ExpectGradient(
        agent.actor().bc_flow(),
        [&] {
          agent.rng() = actor_saved;
          m.clear();
          agent.ActorGradients(batch, m);
          return Metric(m, "bc_flow_loss");
        },
        kSmooth, "DFC BC flow");
  }
}

}  // namespace
}  // namespace dfc::learner
