// Shared helpers of the agent tests: tiny double-precision agents and batches for the
// finite-difference checks, small float agents and batches for the step tests, and the gradient
// check of one network's parameters through an agent phase.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/batch.h"
#include "common/nn/mlp.h"
#include "common/rng.h"
#include "learner/agents/agent.h"
#include "tests/support/grad_check.h"

namespace dfc::learner::testing {

// Losses built from a few smooth pieces are checked to 1e-6; the quantile loss (a sort, Huber's
// switch) and the clip in the actor loss are piecewise smooth, so those allow 1e-5.
inline constexpr double kSmooth = 1e-6, kPiecewise = 1e-5;

inline AgentOptions Tiny(const char* agent, bool quantile_head = false) {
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

inline DoubleBatch RandomDoubleBatch(const AgentOptions& o) {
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

inline double SquaredNorm(std::span<const double> g) {
  double sum = 0;
  for (double x : g) sum += x * x;
  return sum;
}

// Checks d loss / d params of `net` against its grad buffer after `loss` ran once; the analytic
// gradient must also be non-trivial (an all-zero gradient, e.g. from a clip everywhere, would pass
// the comparison without testing anything).
inline void ExpectGradient(nn::Mlp<double>& net, const std::function<double()>& loss,
                           double tolerance, const std::string& what) {
  loss();
  const std::vector<double> analytic(net.grads().begin(), net.grads().end());
  EXPECT_GT(SquaredNorm(analytic), 1e-12) << what << ": zero gradient";
  const auto r = dfc::testing::CheckGradient(net.params(), analytic, loss);
  EXPECT_LT(r.max_error, tolerance) << what << ": param " << r.worst_index << " analytic "
                                    << r.analytic << " numeric " << r.numeric;
}

inline double Metric(const StepMetrics& m, const char* name) {
  for (const auto& [key, value] : m) {
    if (std::string(key) == name) return value;
  }
  ADD_FAILURE() << "no metric " << name;
  return 0;
}

inline AgentOptions Small(const char* agent, bool head = false) {
  AgentOptions o;
  o.agent = agent;
  o.obs_dim = 4;
  o.action_dim = 2;
  o.hidden = {32, 32};
  o.batch_size = 64;
  o.num_return_samples = 9;
  o.flow_steps = 4;
  o.quantile_head = head;
  o.seed = 5;
  return o;
}

inline Batch RandomBatch(const AgentOptions& o, std::uint64_t seed) {
  Batch b = MakeBatch(o.batch_size, o.obs_dim, o.action_dim);
  Rng rng(seed);
  for (int i = 0; i < o.batch_size * o.obs_dim; ++i) {
    b.observations[i] = float(rng.Normal());
    b.next_observations[i] = float(rng.Normal());
  }
  for (int i = 0; i < o.batch_size * o.action_dim; ++i) b.actions[i] = float(rng.Uniform(-1, 1));
  for (int i = 0; i < o.batch_size; ++i) {
    b.rewards[i] = float(rng.Normal());
    b.masks[i] = i % 5 == 0 ? 0.0f : 1.0f;
  }
  return b;
}

}  // namespace dfc::learner::testing
