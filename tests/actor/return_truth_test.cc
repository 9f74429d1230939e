// The truth a critic is read against (actor/return_truth.h): W1 between sample sets, quantiles,
// Huber quantiles (the fixed point of the main critic's loss), and Monte Carlo returns of a
// policy from a state-action in a real MuJoCo maze.
#include "actor/return_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "actor/envs/registry.h"
#include "tests/support/constant_policy.h"

namespace dfc::actor {
namespace {

TEST(Wasserstein1Test, IsTheAreaBetweenQuantileFunctions) {
  const std::vector<double> a = {0, 1, 2, 3};
  EXPECT_DOUBLE_EQ(Wasserstein1(a, a), 0);
  EXPECT_NEAR(Wasserstein1(a, {0.5, 1.5, 2.5, 3.5}), 0.5, 1e-12);  // a shift by 0.5
  // Different sizes: {0, 1} and {0, 0, 1, 1} are one law; {0} against {0, 1} is half a unit.
  EXPECT_NEAR(Wasserstein1({0, 1}, {0, 0, 1, 1}), 0, 1e-12);
  EXPECT_NEAR(Wasserstein1({0}, {0, 1}), 0.5, 1e-12);
  // {0, 3} against {1, 2, 2}: u in [0, 1/3) |0-1|, [1/3, 1/2) |0-2|, [1/2, 1) |3-2|.
  EXPECT_NEAR(Wasserstein1({0, 3}, {1, 2, 2}), 1.0 / 3 + 2 * (1.0 / 6) + 0.5, 1e-12);
}

TEST(QuantileTest, MidpointsAndEmpiricalQuantiles) {
  const std::vector<double> taus = QuantileMidpoints(4);
  ASSERT_EQ(taus.size(), 4u);
  EXPECT_DOUBLE_EQ(taus[0], 1.0 / 8);
  EXPECT_DOUBLE_EQ(taus[3], 7.0 / 8);
  const std::vector<double> z = {10, 20, 30, 40};
  EXPECT_EQ(EmpiricalQuantile(z, 0.1), 10);
  EXPECT_EQ(EmpiricalQuantile(z, 0.25), 10);
  EXPECT_EQ(EmpiricalQuantile(z, 0.26), 20);
  EXPECT_EQ(EmpiricalQuantile(z, 0.99), 40);
}

// The +-1 coin: the tau-quantile is -1 below 1/2 and +1 above. Huber quantiles at kappa 1 solve
// tau (1 - q) = (1 - tau) for q >= 0, i.e. q = tau / (1 - tau) - 1 below 1/2 (and the mirror
// image above), so over uniform tau their W1 to the law is 2 (ln 2 - 1/2) = 0.386, the figure
// the quantile Huber loss's bias is quoted with; a small kappa gives the quantiles.
TEST(HuberQuantileTest, BimodalCoinAtKappaOneSitsW1PointThreeEightFromTheLaw) {
  std::vector<double> coin(1000, -1.0);
  coin.insert(coin.end(), 1000, 1.0);
  for (double tau : {0.05, 0.2, 0.4}) {
    EXPECT_NEAR(HuberQuantile(coin, tau, 1.0), tau / (1 - tau) - 1, 1e-9) << tau;
    EXPECT_NEAR(HuberQuantile(coin, 1 - tau, 1.0), 1 - tau / (1 - tau), 1e-9) << tau;
    EXPECT_NEAR(HuberQuantile(coin, tau, 1e-3), -1.0, 1e-3) << tau;
  }
  std::vector<double> huber;
  for (double tau : QuantileMidpoints(201)) huber.push_back(HuberQuantile(coin, tau, 1.0));
  EXPECT_NEAR(Wasserstein1(huber, coin), 2 * (std::log(2.0) - 0.5), 2e-3);
  huber.clear();
  for (double tau : QuantileMidpoints(201)) huber.push_back(HuberQuantile(coin, tau, 0.01));
  EXPECT_LT(Wasserstein1(huber, coin), 0.01);
}

using testing::ConstantPolicy;

TEST(RolloutReturnsTest, StandingStillIsTheDiscountedTimeLimit) {
  auto env = MakeMazeEnv("pointmaze-tworoute-v0");
  ASSERT_TRUE(env.ok()) << env.status().message();
  ConstantPolicy still(0, 0);
  const auto start = (*env)->grid().Center((*env)->maze().start);
  const double gamma = 0.99;
  const MonteCarloReturns mc =
      RolloutReturns(**env, still, {start[0], start[1]}, {0, 0}, gamma, 3, /*seed=*/1);
  const int t = (*env)->spec().max_episode_steps;
  ASSERT_EQ(mc.returns.size(), 3u);
  for (double g : mc.returns) EXPECT_NEAR(g, -(1 - std::pow(gamma, t)) / (1 - gamma), 1e-9);
  EXPECT_EQ(mc.truncated, 3);
  EXPECT_NEAR(mc.std, 0, 1e-12);
  // From the goal the first step succeeds: reward 0, no bootstrap past it.
  const auto goal = (*env)->grid().Center((*env)->maze().goal);
  const MonteCarloReturns at_goal =
      RolloutReturns(**env, still, {goal[0], goal[1]}, {0, 0}, gamma, 2, 1);
  EXPECT_EQ(at_goal.returns, (std::vector<double>{0, 0}));
  EXPECT_EQ(at_goal.truncated, 0);
}

// The risky maze's shortcut: walking +x along the top corridor from the start crosses the risky
// cells, where each step draws the -50 penalty with probability 0.02. The returns are then a
// mixture (no penalty, one, two...), identical across calls with one seed.
TEST(RolloutReturnsTest, RiskyShortcutReturnsAreMultimodalAndSeeded) {
  auto env = MakeMazeEnv("pointmaze-risky-v0");
  ASSERT_TRUE(env.ok()) << env.status().message();
  ConstantPolicy right(1, 0);
  const auto start = (*env)->grid().Center((*env)->maze().start);
  const MonteCarloReturns a =
      RolloutReturns(**env, right, {start[0], start[1]}, {1, 0}, 1.0, 200, /*seed=*/7);
  const MonteCarloReturns b =
      RolloutReturns(**env, right, {start[0], start[1]}, {1, 0}, 1.0, 200, /*seed=*/7);
  EXPECT_EQ(a.returns, b.returns);
  EXPECT_EQ(a.truncated, 0);  // the corridor leads to the goal
  // Undiscounted: -(steps to the goal) - 50 x penalties. The best return is the clean walk;
  // several rollouts took at least one penalty, 50 below it.
  const double clean = a.returns.back();
  int penalised = 0;
  std::set<long> modes;
  for (double g : a.returns) {
    penalised += g < clean - 40;
    modes.insert(std::lround((clean - g) / 50));
  }
  EXPECT_GT(penalised, 20);
  EXPECT_LT(penalised, 180);
  EXPECT_GE(modes.size(), 2u);
  EXPECT_NEAR(
      a.mean,
      [&] {
        double s = 0;
        for (double g : a.returns) s += g;
        return s / a.returns.size();
      }(),
      1e-9);
}

}  // namespace
}  // namespace dfc::actor
