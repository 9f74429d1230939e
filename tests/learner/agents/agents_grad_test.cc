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
#include "tests/support/grad_check.h"

namespace dfc::learner {
namespace {

using testing::CheckGradient;

// Losses built from a few smooth pieces are checked to 1e-6; the quantile loss (a sort, Huber's
// switch) and the clip in the actor loss are piecewise smooth, so those allow 1e-5.
constexpr double kSmooth = 1e-6, kPiecewise = 1e-5;

AgentOptions Tiny(const char* agent, bool quantile_head = false) {
  AgentOptions o;
  o.agent = agent;
  o.obs_dim = 3;
  o.action_dim = 2;
  o.hidden = {6, 5};
  o.batch_size = 4;
  o.num_return_samples = 5;
  o.flow_steps = 3;
  o.alpha = 2.0;
  o.quantile_head = quantile_head;
  o.seed = 3;
  return o;
}

struct DoubleBatch {
  std::vector<double> obs, act, rew, next, mask;
  BatchView<double> view(int rows) const {
    return {rows, obs.data(), act.data(), rew.data(), next.data(), mask.data()};
  }
};

DoubleBatch RandomBatch(const AgentOptions& o) {
  Rng rng(11);
  DoubleBatch b;
  for (int i = 0; i < o.batch_size * o.obs_dim; ++i) {
    b.obs.push_back(rng.Normal());
    b.next.push_back(rng.Normal());
  }
  for (int i = 0; i < o.batch_size * o.action_dim; ++i) b.act.push_back(rng.Uniform(-0.9, 0.9));
  for (int i = 0; i < o.batch_size; ++i) {
    b.rew.push_back(rng.Normal());
    b.mask.push_back(i == 2 ? 0.0 : 1.0);
  }
  return b;
}

// Checks d loss / d params of `net` against its grad buffer after `loss` ran once.
void ExpectGradient(nn::Mlp<double>& net, const std::function<double()>& loss, double tolerance,
                    const char* what) {
  loss();
  const std::vector<double> analytic(net.grads().begin(), net.grads().end());
  const auto r = CheckGradient(net.params(), analytic, loss);
  EXPECT_LT(r.max_error, tolerance) << what << ": param " << r.worst_index << " analytic "
                                    << r.analytic << " numeric " << r.numeric;
}

double Metric(const StepMetrics& m, const char* name) {
  for (const auto& [key, value] : m) {
    if (std::string(key) == name) return value;
  }
  ADD_FAILURE() << "no metric " << name;
  return 0;
}

TEST(AgentsGradTest, FqlCriticBcFlowAndActorLosses) {
  for (bool q_min : {false, true}) {
    AgentOptions o = Tiny("fql");
    o.q_agg_min = q_min;
    FqlAgent<double> agent(o);
    const DoubleBatch data = RandomBatch(o);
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
    const DoubleBatch data = RandomBatch(o);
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
