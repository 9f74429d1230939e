// Statistical tests that the float agents learn what the algorithms promise, on problems built
// here whose answers are known in closed form: the BC flow reproduces a bimodal action law, DFC's
// critics reproduce a bimodal return law (where FQL's scalar critic gets only its mean), DFC
// bootstraps a return distribution through its EMA flow critic and the masks, and both agents'
// one-step policies beat the data on a small offline task with mixed-quality actions.
//
// Fixed seeds, small networks ([64, 64]), batches sampled from a replay::ReplayTable filled here.
// Every tolerance says why it is what it is; the values measured at the time of writing are in the
// comments ("measured ...") to show the margin each assertion has.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numeric>
#include <vector>

#include "learner/agents/agent.h"
#include "learner/agents/dfc.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/flow_ode.h"
#include "learner/agents/fql.h"
#include "replay/table.h"

namespace dfc::learner {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers.

// Writes one transition's fields; the table copies them.
struct Transition {
  std::vector<float> obs, action, next_obs;
  float reward = 0;
  float mask = 1;
};
using TransitionGen = std::function<void(Rng&, Transition&)>;

// A table of n transitions drawn from gen (the "offline dataset" of a test).
// (ReplayTable holds a mutex and does not move: tests hold it by pointer.)
std::unique_ptr<replay::ReplayTable> MakeTable(int obs_dim, int action_dim, int n,
                                               std::uint64_t seed, const TransitionGen& gen) {
  auto table = std::make_unique<replay::ReplayTable>(
      replay::TableSpec{.obs_dim = obs_dim, .action_dim = action_dim, .capacity = n});
  Rng rng(seed);
  Transition t{std::vector<float>(obs_dim), std::vector<float>(action_dim),
               std::vector<float>(obs_dim)};
  for (int i = 0; i < n; ++i) {
    gen(rng, t);
    table->Append({.observations = t.obs.data(),
                   .actions = t.action.data(),
                   .rewards = t.reward,
                   .next_observations = t.next_obs.data(),
                   .masks = t.mask,
                   .terminals = 1 - t.mask});
  }
  return table;
}

// `steps` gradient steps of any agent with a TrainStep(BatchView<float>, StepMetrics&).
template <typename AgentT>
void Train(AgentT& agent, const replay::ReplayTable& table, int steps, std::uint64_t seed) {
  Batch batch = table.MakeBatch(agent.options().batch_size);
  Rng rng(seed);
  StepMetrics metrics;
  for (int i = 0; i < steps; ++i) {
    table.Sample(rng, batch);
    const Status s = agent.TrainStep(View(batch), metrics);
    ASSERT_TRUE(s.ok()) << "step " << i << ": " << s.message();
  }
}

double Mean(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double Std(const std::vector<double>& x) {
  const double m = Mean(x);
  double v = 0;
  for (double xi : x) v += (xi - m) * (xi - m);
  return std::sqrt(v / static_cast<double>(x.size()));
}

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The quantile function of an equal-weight mixture of N(centers_k, sigma^2), by bisection on its
// CDF (to 1e-10, far below any tolerance here).
double MixtureQuantile(const std::vector<double>& centers, double sigma, double tau) {
  auto cdf = [&](double x) {
    double c = 0;
    for (double mu : centers) c += NormalCdf((x - mu) / sigma);
    return c / static_cast<double>(centers.size());
  };
  double lo = *std::min_element(centers.begin(), centers.end()) - 10 * sigma;
  double hi = *std::max_element(centers.begin(), centers.end()) + 10 * sigma;
  while (hi - lo > 1e-10) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < tau ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// W1 between the empirical law of `samples` (sorted here) and a law given by its quantile
// function: (1/N) sum_i |x_(i) - F^-1(tau_i)|, tau_i = (2i - 1) / (2N), i = 1..N.
double W1ToQuantiles(std::vector<double> samples, const std::function<double(double)>& quantile) {
  std::sort(samples.begin(), samples.end());
  const double n = static_cast<double>(samples.size());
  double w = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    w += std::abs(samples[i] - quantile((2.0 * static_cast<double>(i) + 1.0) / (2.0 * n)));
  }
  return w / n;
}

// DFC's critics at probe pairs (s, a), read from 8 snapshots of the agent, 50 steps apart over the
// last 400 of `steps` training steps, and pooled: 8 calls of ReturnSamples per snapshot and probe.
//  - Snapshots: at the critics' learning rates here (1e-3) a single snapshot carries the last
//    batches' noise (measured: single-snapshot means up to 0.17 off the truth); the pool
//    is the average law over the tail of training (Polyak-Ruppert averaging of the estimate).
//  - Calls: the noise-input main critic and the flow critic draw their M base noises afresh in
//    each call, so one call's M sorted samples differ from the quantiles at tau_i by sampling
//    alone (for the +-1 law of the one-step tests W1 = 2 |#negatives - M/2| / M, whose mean is
//    ~0.2 at M = 16 even for a perfect critic); 64 calls * M samples bring that floor to ~0.025.
//    The quantile head is deterministic: every call gives the same M values.
struct Pooled {
  std::vector<double> main, flow;
  std::vector<float> main_one_call;  // the last snapshot's first M main-critic values, ascending
};
struct Probe {
  std::vector<float> obs, action;
};

std::vector<Pooled> TrainAndPool(DfcAgent<float>& agent, const replay::ReplayTable& table,
                                 int steps, std::uint64_t seed, const std::vector<Probe>& probes) {
  constexpr int kSnapshots = 8, kGap = 50, kCalls = 8;
  const int m = agent.options().num_return_samples;
  std::vector<float> main(m), flow(m);
  std::vector<Pooled> pooled(probes.size());
  Train(agent, table, steps - kSnapshots * kGap, seed);
  for (int snap = 0; snap < kSnapshots; ++snap) {
    Train(agent, table, kGap, seed + 1 + snap);
    for (std::size_t k = 0; k < probes.size(); ++k) {
      for (int c = 0; c < kCalls; ++c) {
        agent.ReturnSamples(probes[k].obs.data(), probes[k].action.data(), main.data(),
                            flow.data());
        if (c == 0) pooled[k].main_one_call = main;
        pooled[k].main.insert(pooled[k].main.end(), main.begin(), main.end());
        pooled[k].flow.insert(pooled[k].flow.end(), flow.begin(), flow.end());
      }
    }
  }
  return pooled;
}

AgentOptions SmallOptions(const char* agent, int obs_dim, int action_dim) {
  AgentOptions o;
  o.agent = agent;
  o.obs_dim = obs_dim;
  o.action_dim = action_dim;
  o.hidden = {64, 64};
  o.batch_size = 128;
  o.num_return_samples = 16;
  o.flow_steps = 10;
  o.seed = 1;
  return o;
}

class LearningTest : public testing::Test {
 protected:
  void SetUp() override { omp_set_num_threads(2); }
};

// ---------------------------------------------------------------------------------------------
// 1. The BC flow alone (FlowActor::ComputeBcFlowGrad + AdamStep; the one-step policy gets zero
// gradients, so its Adam leaves it unchanged) on 1-D actions from two modes, then K-step Euler
// samples of the flow from many noises (EulerIntegrate on bc_flow(), clipped as the actor clips).

TEST_F(LearningTest, BcFlowReproducesABimodalActionDistribution) {
  constexpr double kMode = 0.6, kModeStd = 0.05;
  AgentOptions o = SmallOptions("fql", 1, 1);
  o.batch_size = 256;
  o.actor_lr = 1e-3;  // larger than the paper's 3e-4 so that a few thousand steps suffice
  FlowActor<float> actor(o, /*seed=*/3);
  Rng rng(11);
  std::vector<float> obs(o.batch_size, 0.5f), actions(o.batch_size);
  double loss = 0;
  for (int step = 0; step < 3000; ++step) {
    for (float& a : actions) {
      a = static_cast<float>((rng.UniformDouble() < 0.5 ? -kMode : kMode) +
                             kModeStd * rng.Normal());
    }
    loss = actor.ComputeBcFlowGrad(obs.data(), actions.data(), rng);
    actor.AdamStep();
  }
  ASSERT_TRUE(std::isfinite(loss));

  constexpr int kSamples = 4096;
  std::vector<float> input(kSamples * 3), x(kSamples), velocity(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    input[i * 3] = 0.5f;  // the observation column
    x[i] = static_cast<float>(rng.Normal());
  }
  nn::InferenceWorkspace<float> ws = actor.bc_flow().MakeInferenceWorkspace(kSamples);
  EulerIntegrate(actor.bc_flow(), kSamples, /*cond_dim=*/1, /*x_dim=*/1, o.flow_steps, input.data(),
                 x.data(), velocity.data(), ws);
  int near_minus = 0, near_plus = 0, middle = 0;
  for (float& a : x) {
    a = std::clamp(a, -1.0f, 1.0f);
    near_minus += std::abs(a + kMode) < 0.15;
    near_plus += std::abs(a - kMode) < 0.15;
    middle += std::abs(a) < 0.2;
  }
  const double f_minus = double(near_minus) / kSamples, f_plus = double(near_plus) / kSamples,
               f_mid = double(middle) / kSamples;
  std::printf("bc flow: %.3f near -0.6, %.3f near +0.6, %.3f within 0.2 of 0 (loss %.4f)\n",
              f_minus, f_plus, f_mid, loss);
  // Each mode holds half the data, all of it within 3 std (0.15) of its centre: a flow that
  // reproduces the law puts ~50% there; 30% leaves room for the 10-step Euler error and the
  // imbalance of a fit, and a flow that collapsed to one mode fails it. Measured 0.42 and 0.46.
  EXPECT_GE(f_minus, 0.30);
  EXPECT_GE(f_plus, 0.30);
  // The data has no mass within 0.2 of 0 (8 std from either mode). A Gaussian fit (mean 0, std
  // ~0.6) would put 26% there and a unimodal mean-seeking fit more; 10% allows for trajectories
  // still between the modes after 10 Euler steps. Measured 0.04.
  EXPECT_LT(f_mid, 0.10);
}

// ---------------------------------------------------------------------------------------------
// 2. A one-step MDP (every mask 0) at a fixed state with rewards +1 or -1 with probability 1/2 each
// plus N(0, 0.05^2), independent of the action: the return law at every (s, a) is the mixture
// 0.5 N(-1, 0.05^2) + 0.5 N(1, 0.05^2), mean 0.

constexpr double kRewardNoise = 0.05;

std::unique_ptr<replay::ReplayTable> BimodalRewardTable() {
  return MakeTable(1, 1, 20000, /*seed=*/21, [](Rng& rng, Transition& t) {
    t.obs[0] = t.next_obs[0] = 0.5f;
    t.action[0] = static_cast<float>(rng.Uniform(-1, 1));
    t.reward =
        static_cast<float>((rng.UniformDouble() < 0.5 ? -1.0 : 1.0) + kRewardNoise * rng.Normal());
    t.mask = 0;
  });
}

double BimodalQuantile(double tau) { return MixtureQuantile({-1.0, 1.0}, kRewardNoise, tau); }

constexpr float kProbeActions[] = {-0.8f, 0.0f, 0.8f};  // where the critics are read
constexpr int kDfcOneStepSteps = 1500;

// The minimiser over q of E rho_tau(R - q) for the quantile Huber loss of losses.h (weight
// |tau - 1{u < 0}|, Huber H_kappa) under the bimodal law above, by bisection on its derivative,
// which is decreasing in q: tau E[clip(u, 0, kappa)] = (1 - tau) E[clip(-u, 0, kappa)], u = R - q.
// As kappa -> 0 it is the tau-quantile; at kappa = 1 with modes 2 apart it is pulled far toward
// the median (an expectile-like "Huber quantile"). Expectations by a 401-point grid over +-6 std
// of each Gaussian component (error far below 1e-3).
double BimodalHuberQuantile(double tau, double kappa) {
  std::vector<double> r, w;
  for (double centre : {-1.0, 1.0}) {
    for (int g = -200; g <= 200; ++g) {
      const double x = g * 0.03;
      r.push_back(centre + kRewardNoise * x);
      w.push_back(std::exp(-0.5 * x * x));
    }
  }
  const double wsum = std::accumulate(w.begin(), w.end(), 0.0);
  auto slope = [&](double q) {  // -dE[rho]/dq
    double d = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const double u = r[k] - q;
      d += w[k] * (u >= 0 ? tau * std::min(u, kappa) : -(1 - tau) * std::min(-u, kappa));
    }
    return d / wsum;
  };
  double lo = -2, hi = 2;
  while (hi - lo > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (slope(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Trains DFC (noise-input or quantile-head main critic, Huber kappa) on the one-step MDP; returns
// the pooled critics' samples at three actions.
std::vector<Pooled> TrainDfcOnBimodalReturns(bool quantile_head, double kappa) {
  const auto table = BimodalRewardTable();
  AgentOptions o = SmallOptions("dfc", 1, 1);
  o.quantile_head = quantile_head;
  o.huber_kappa = kappa;
  o.flow_critic_lr = 1e-3;  // the paper's 1e-4 (and 3e-4) need more steps than a unit test has
  o.critic_lr = 1e-3;
  DfcAgent<float> agent(o);
  std::vector<Probe> probes;
  for (float a : kProbeActions) probes.push_back({{0.5f}, {a}});
  return TrainAndPool(agent, *table, kDfcOneStepSteps, /*seed=*/22, probes);
}

// The true law's quantiles are the target of the flow critic always and of the main critic when
// kappa is small against the return scale. Here kappa = 0.02 (the default 1 is the scale of these
// returns, see DfcMainCriticWithDefaultKappaLearnsHuberQuantiles); its own shrinkage toward the
// median, at most kappa (1 - tau) / tau, adds 2 kappa (ln 2 - 1/2) < 0.01 to W1. (kappa 0.1 gave
// a main-critic std of 0.96 against 0.98 at 0.02 and the law's 1.0.)
constexpr double kSmallKappa = 0.02;

void CheckBimodalQuantiles(bool quantile_head) {
  const std::vector<Pooled> pooled = TrainDfcOnBimodalReturns(quantile_head, kSmallKappa);
  for (std::size_t k = 0; k < pooled.size(); ++k) {
    const Pooled& p = pooled[k];
    const float a = kProbeActions[k];
    const double w1_main = W1ToQuantiles(p.main, BimodalQuantile);
    const double w1_flow = W1ToQuantiles(p.flow, BimodalQuantile);
    const std::vector<double> one(p.main_one_call.begin(), p.main_one_call.end());
    const double w1_one = W1ToQuantiles(one, BimodalQuantile);
    std::printf(
        "dfc%s a=%+.1f: W1 main %.3f (one call %.3f), W1 flow %.3f, main mean %.3f std "
        "%.3f\n",
        quantile_head ? " (quantile head)" : "", a, w1_main, w1_one, w1_flow, Mean(p.main),
        Std(p.main));
    // 0.15: 7.5% of the distance between the modes. A critic that learnt only the mean (a point
    // at 0) is at W1 = 1, one that blurred the modes into a uniform on [-1, 1] at 0.5. The slack
    // is the finite network's smoothing of the jump at tau = 1/2, the noise critic's finite-M
    // narrowing (see the chain tests), the kappa shrinkage (< 0.01) and fitting noise. Measured:
    // noise critic 0.03-0.07, quantile head 0.01 (one call 0.01-0.03), flow critic 0.03-0.06.
    EXPECT_LT(w1_main, 0.15) << "main critic at a = " << a;
    EXPECT_LT(w1_flow, 0.15) << "flow critic at a = " << a;
    if (quantile_head) {
      // The head's M outputs are the quantiles at tau_i themselves: the W1 of a single call.
      EXPECT_LT(w1_one, 0.15) << "quantile head at a = " << a;
    }
  }
}

TEST_F(LearningTest, DfcNoiseCriticMatchesABimodalOneStepReturn) {
  CheckBimodalQuantiles(/*quantile_head=*/false);
}

TEST_F(LearningTest, DfcQuantileHeadMatchesABimodalOneStepReturn) {
  CheckBimodalQuantiles(/*quantile_head=*/true);
}

// With the default kappa = 1 (docs/readings.md, "What the paper states"), equal to the returns'
// scale here, the main critic converges to its loss's minimiser, the Huber quantiles of the law,
// not to the quantiles (its std is ~0.66 against the law's 1.0): the expected behaviour of the
// quantile Huber loss, not a defect, and negligible at the O(100) returns of the benchmarks. The
// flow critic (flow matching, no kappa) still gets the law itself.
TEST_F(LearningTest, DfcMainCriticWithDefaultKappaLearnsHuberQuantiles) {
  const std::vector<Pooled> pooled = TrainDfcOnBimodalReturns(/*quantile_head=*/false, 1.0);
  auto huber_quantile = [](double tau) { return BimodalHuberQuantile(tau, 1.0); };
  for (std::size_t k = 0; k < pooled.size(); ++k) {
    const Pooled& p = pooled[k];
    const double w1_huber = W1ToQuantiles(p.main, huber_quantile);
    const double w1_true = W1ToQuantiles(p.main, BimodalQuantile);
    const double w1_flow = W1ToQuantiles(p.flow, BimodalQuantile);
    std::printf(
        "dfc kappa 1 a=%+.1f: main W1 to Huber quantiles %.3f, to the law %.3f; flow W1 "
        "%.3f\n",
        kProbeActions[k], w1_huber, w1_true, w1_flow);
    // 0.1: as the 0.15 above, less the kappa shrinkage, which this reference includes. The Huber
    // quantiles themselves are at W1 ~0.4 from the law, so this cannot pass by learning the law.
    // Measured 0.04-0.05 (to the law: 0.41-0.43).
    EXPECT_LT(w1_huber, 0.1) << "a = " << kProbeActions[k];
    EXPECT_LT(w1_flow, 0.15) << "a = " << kProbeActions[k];
  }
}

TEST_F(LearningTest, FqlCriticGetsOnlyTheMeanOfABimodalOneStepReturn) {
  const auto table = BimodalRewardTable();
  AgentOptions o = SmallOptions("fql", 1, 1);
  o.batch_size = 256;
  FqlAgent<float> agent(o);
  Train(agent, *table, 1500, /*seed=*/23);
  // Q is then averaged over 20 snapshots 25 steps apart (Polyak-Ruppert): a single snapshot
  // carries the last batches' noise (the mean of 256 +-1 rewards has std 0.0625; measured offsets
  // of -0.08 to -0.14 after 2000 steps at lr 3e-4), the average the critic's estimate.
  const std::vector<float> obs(5, 0.5f), actions = {-0.8f, -0.4f, 0.0f, 0.4f, 0.8f};
  std::vector<float> q(5);
  std::vector<double> q_avg(5, 0.0);
  for (int snapshot = 0; snapshot < 20; ++snapshot) {
    Train(agent, *table, 25, /*seed=*/100 + snapshot);
    agent.QValues(obs.data(), actions.data(), 5, q.data());
    for (int i = 0; i < 5; ++i) q_avg[i] += q[i] / 20.0;
  }
  for (int i = 0; i < 5; ++i) {
    std::printf("fql a=%+.1f: Q %.4f (averaged)\n", actions[i], q_avg[i]);
    // The mean return is 0 (the table's empirical mean is within 0.01 of it). 0.1: what remains
    // of the batch noise after averaging, and the critic's smoothing over actions. Measured
    // |Q| <= 0.03.
    EXPECT_LT(std::abs(q_avg[i]), 0.1) << "a = " << actions[i];
    // FQL's critic is a point estimate: the W1 of a point at Q to the +-1 law is E|R - Q|, about
    // 1 here, against the 0.15 DFC's critics reach above.
    EXPECT_GT(W1ToQuantiles(std::vector<double>(64, q_avg[i]), BimodalQuantile), 0.8);
  }
}

// ---------------------------------------------------------------------------------------------
// 3. A chain s0 -> s1 -> terminal with stochastic rewards, gamma 0.9, masks 1 then 0:
//   r0 ~ N(1, 0.5^2), r1 = 0 or 2 with probability 1/2 each;
//   Z(s1) = r1: mean 1, std 1;  Z(s0) = r0 + 0.9 r1: mean 1.9, std sqrt(0.25 + 0.81).
// Observations one-hot (s0 = [1, 0], s1 = [0, 1], terminal = [0, 0]); actions uniform and
// irrelevant. Z(s0) is learnt only by bootstrapping through the EMA flow critic at (s1, a').

// std_tolerance: the main critic's, per variant (see the two tests).
void CheckChain(bool quantile_head, double std_tolerance) {
  constexpr double kGamma = 0.9, kR0Mean = 1.0, kR0Std = 0.5;
  // r1 in {0, 2} with probability 1/2: mean 1, variance 1.
  const double r1_mean = 1.0, r1_var = 1.0;
  const double mean_s1 = r1_mean, std_s1 = std::sqrt(r1_var);
  const double mean_s0 = kR0Mean + kGamma * r1_mean;
  const double std_s0 = std::sqrt(kR0Std * kR0Std + kGamma * kGamma * r1_var);

  const auto table = MakeTable(2, 1, 20000, /*seed=*/31, [&](Rng& rng, Transition& t) {
    const bool first = rng.UniformDouble() < 0.5;
    t.action[0] = static_cast<float>(rng.Uniform(-1, 1));
    if (first) {
      t.obs = {1, 0};
      t.next_obs = {0, 1};
      t.reward = static_cast<float>(kR0Mean + kR0Std * rng.Normal());
      t.mask = 1;
    } else {
      t.obs = {0, 1};
      t.next_obs = {0, 0};
      t.reward = rng.UniformDouble() < 0.5 ? 0.0f : 2.0f;
      t.mask = 0;
    }
  });
  AgentOptions o = SmallOptions("dfc", 2, 1);
  o.quantile_head = quantile_head;
  o.discount = kGamma;
  o.flow_critic_lr = 1e-3;  // as in the one-step test: the paper's 1e-4 is too slow for a test
  o.critic_lr = 1e-3;
  o.target_tau = 0.01;  // EMA time constant 100 steps instead of 200, for the same reason
  // The returns' spread (std ~1) is the default kappa's scale: see the one-step tests.
  o.huber_kappa = kSmallKappa;
  DfcAgent<float> agent(o);
  const std::vector<Probe> probes = {
      {{1, 0}, {-0.5f}}, {{1, 0}, {0.5f}}, {{0, 1}, {-0.5f}}, {{0, 1}, {0.5f}}};
  const std::vector<Pooled> pooled = TrainAndPool(agent, *table, 2000, /*seed=*/32, probes);

  // A perfect M-quantile critic holds the law's quantiles at tau_i, whose spread is below the
  // law's std (the tails beyond tau_1 and tau_M are cut): the reference for what M = 16 can show.
  // Z(s0) = 0.5 N(1, 0.5^2) + 0.5 N(1 + 0.9 * 2, 0.5^2) exactly; Z(s1) = {0, 2}: grid std 1.
  auto grid_std = [&](const std::function<double(double)>& quantile) {
    std::vector<double> q(o.num_return_samples);
    for (int i = 0; i < o.num_return_samples; ++i) {
      q[i] = quantile((2.0 * i + 1) / (2.0 * o.num_return_samples));
    }
    return Std(q);
  };
  const double grid_std_s0 = grid_std([&](double tau) {
    return MixtureQuantile({kR0Mean, kR0Mean + kGamma * 2}, kR0Std, tau);
  });
  for (std::size_t k = 0; k < probes.size(); ++k) {
    const bool s0 = k < 2;
    const Pooled& p = pooled[k];
    const double mean = s0 ? mean_s0 : mean_s1, std = s0 ? std_s0 : std_s1;
    const double std_grid = s0 ? grid_std_s0 : 1.0;
    std::printf(
        "chain%s %s a=%+.1f: main mean %.3f std %.3f, flow mean %.3f std %.3f (true mean "
        "%.3f std %.3f, M-quantile std %.3f)\n",
        quantile_head ? " (quantile head)" : "", s0 ? "s0" : "s1", probes[k].action[0],
        Mean(p.main), Std(p.main), Mean(p.flow), Std(p.flow), mean, std, std_grid);
    const char* where = s0 ? "s0" : "s1";
    // 0.1 on the means (5% of Z(s0)'s mean, a tenth of its std): the critics' fitting noise at
    // lr 1e-3 left after the snapshot average, and at s0 the lag of the EMA target. A chain that
    // ignored the mask (bootstrapped s1 from the terminal) or the bootstrap (Z(s0) = r0) would be
    // off by >= 0.9.
    EXPECT_NEAR(Mean(p.main), mean, 0.1) << "main critic at " << where;
    EXPECT_NEAR(Mean(p.flow), mean, 0.1) << "flow critic at " << where;
    // Z(s0) without the bootstrapped spread, or bootstrapped from a collapsed (mean-only) flow
    // critic, would have std 0.5; so would a scalar critic's 0 fail at s1.
    EXPECT_NEAR(Std(p.main), std, std_tolerance) << "main critic at " << where;
    // 0.1 on the flow critic's std (10%): its fitting noise and 10-step Euler error, and the
    // sampling of the 1024 pooled samples (~2%). Flow matching has no kappa or M-grid effect.
    EXPECT_NEAR(Std(p.flow), std, 0.1) << "flow critic at " << where;
  }
}

// The default main critic. Its std tolerance is 0.15: measured 0.93-0.95 at s0 (true 1.03) and
// 0.97 at s1 (true 1.0). The noise critic is trained by sorting M fresh draws Z(xi_1..M) against
// tau_i, and at finite M the law it settles on is narrower than the target's: the same run at
// M = 32 measured 0.977 at s0, and the quantile head (next test) 1.009, the M-quantile spread.
// A finite-M property of that training (docs/readings.md A1), not a bootstrapping error: the
// means, the flow critic and the quantile head are all on target.
TEST_F(LearningTest, DfcBootstrapsAStochasticChainThroughTheFlowCritic) {
  CheckChain(/*quantile_head=*/false, /*std_tolerance=*/0.15);
}

// The quantile head holds the M quantiles directly, so its std is the M-quantile spread (1.013 at
// s0, 1.0 at s1; measured 1.009 and 0.99); 0.06 covers that gap (0.017), the kappa shrinkage
// and fitting noise.
TEST_F(LearningTest, DfcQuantileHeadBootstrapsAStochasticChainThroughTheFlowCritic) {
  CheckChain(/*quantile_head=*/true, /*std_tolerance=*/0.06);
}

// ---------------------------------------------------------------------------------------------
// 4. A small offline task: a 2-D point at p ~ U[-0.8, 0.8]^2 must move to the goal at the origin
// in one step: next position p + a, reward -|p + a| (mask 0). The expert action is -p; the dataset
// takes it (plus N(0, 0.1^2) per dim) with probability 1/2, and a uniform action in [-1, 1]^2
// otherwise. Behaviour cloning alone reproduces the dataset's mean reward; the Q term of the
// actor loss must move the policy toward the expert.

constexpr double kExpertNoise = 0.1;

double PointReward(const float* p, const float* a) { return -std::hypot(p[0] + a[0], p[1] + a[1]); }

std::unique_ptr<replay::ReplayTable> PointTable() {
  return MakeTable(2, 2, 20000, /*seed=*/41, [](Rng& rng, Transition& t) {
    for (int d = 0; d < 2; ++d) t.obs[d] = static_cast<float>(rng.Uniform(-0.8, 0.8));
    const bool expert = rng.UniformDouble() < 0.5;
    for (int d = 0; d < 2; ++d) {
      t.action[d] =
          static_cast<float>(expert ? -t.obs[d] + kExpertNoise * rng.Normal() : rng.Uniform(-1, 1));
      t.action[d] = std::clamp(t.action[d], -1.0f, 1.0f);
      t.next_obs[d] = t.obs[d] + t.action[d];
    }
    t.reward = static_cast<float>(PointReward(t.obs.data(), t.action.data()));
    t.mask = 0;
  });
}

struct PolicyScore {
  double mean_reward = 0;  // of the policy's actions at fresh states
  double mean_cosine = 0;  // cos(action, -p) over states with |p| >= 0.2
};

template <typename AgentT>
PolicyScore ScorePolicy(AgentT& agent) {
  const int rows = agent.options().batch_size;
  std::vector<float> obs(rows * 2), actions(rows * 2);
  Rng rng(99);
  PolicyScore score;
  int scored = 0, directed = 0;
  for (int round = 0; round < 8; ++round) {
    for (float& x : obs) x = static_cast<float>(rng.Uniform(-0.8, 0.8));
    agent.Act(obs.data(), rows, actions.data());
    for (int i = 0; i < rows; ++i) {
      const float* p = &obs[i * 2];
      const float* a = &actions[i * 2];
      score.mean_reward += PointReward(p, a);
      ++scored;
      const double np = std::hypot(p[0], p[1]), na = std::hypot(a[0], a[1]);
      if (np >= 0.2 && na > 1e-6) {
        score.mean_cosine += -(p[0] * a[0] + p[1] * a[1]) / (np * na);
        ++directed;
      }
    }
  }
  score.mean_reward /= scored;
  score.mean_cosine /= directed;
  return score;
}

AgentOptions PointOptions(const char* agent) {
  AgentOptions o = SmallOptions(agent, 2, 2);
  // The returns here are O(1) (FQL's tasks: O(100)), so alpha is scaled down from the paper's
  // values to give the Q term a comparable weight against the distillation term.
  o.alpha = 1.0;
  return o;
}

double DatasetMeanReward(const replay::ReplayTable& table) {
  const float* r = table.UnsafeColumnData(Index(ColumnId::rewards));
  return std::accumulate(r, r + table.size(), 0.0) / static_cast<double>(table.size());
}

template <typename AgentT>
PolicyScore TrainOnPointTask(AgentT& agent, int steps, double* data_mean) {
  const auto table = PointTable();
  *data_mean = DatasetMeanReward(*table);
  Train(agent, *table, steps, /*seed=*/42);
  return ScorePolicy(agent);
}

// The dataset's mean reward is -0.535 (half expert at ~-0.13, half random at ~-0.9); the
// expert's is -0.13. Better than the data by 0.2 means closing half of that gap, which cloning
// the data does not (FqlSolvesAPointTaskWithMixedQualityData checks that too). Measured: FQL
// -0.138 (cosine 0.977), DFC -0.142 (0.979), the alpha 1e3 control -0.586 (0.413).
constexpr double kPointMargin = 0.2;

TEST_F(LearningTest, FqlSolvesAPointTaskWithMixedQualityData) {
  FqlAgent<float> agent(PointOptions("fql"));
  double data_mean = 0;
  const PolicyScore s = TrainOnPointTask(agent, 2000, &data_mean);
  // Control: the same agent with alpha 1e3 is behaviour cloning (+ distillation) in effect.
  AgentOptions bc_options = PointOptions("fql");
  bc_options.alpha = 1e3;
  FqlAgent<float> bc(bc_options);
  const PolicyScore s_bc = TrainOnPointTask(bc, 2000, &data_mean);
  std::printf(
      "fql point task: policy mean reward %.3f, cosine %.3f; alpha 1e3: %.3f, cosine "
      "%.3f (dataset %.3f)\n",
      s.mean_reward, s.mean_cosine, s_bc.mean_reward, s_bc.mean_cosine, data_mean);
  EXPECT_GT(s.mean_reward, data_mean + kPointMargin);
  // Uniform data actions have mean cosine 0 with the expert direction, the data as a whole ~0.5.
  EXPECT_GT(s.mean_cosine, 0.8);
  // The margin is not reachable by cloning the mixed data: the task needs the critic.
  EXPECT_LT(s_bc.mean_reward, data_mean + kPointMargin);
}

TEST_F(LearningTest, DfcSolvesAPointTaskWithMixedQualityData) {
  AgentOptions o = PointOptions("dfc");
  o.flow_critic_lr = 1e-3;
  o.num_return_samples = 8;  // the rewards are deterministic given (s, a): 8 samples suffice
  DfcAgent<float> agent(o);
  double data_mean = 0;
  const PolicyScore s = TrainOnPointTask(agent, 1500, &data_mean);
  std::printf("dfc point task: policy mean reward %.3f, cosine %.3f (dataset %.3f)\n",
              s.mean_reward, s.mean_cosine, data_mean);
  EXPECT_GT(s.mean_reward, data_mean + kPointMargin);
  EXPECT_GT(s.mean_cosine, 0.8);  // as for FQL
}

}  // namespace
}  // namespace dfc::learner
