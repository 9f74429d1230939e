// Monte Carlo returns from a reset state (actor/reset_rollouts.h) in real MuJoCo envs: every
// rollout starts at Reset(start_seed) and draws its policy noise from seed + k, and the returns do
// not depend on the thread count.
#include "actor/reset_rollouts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "actor/envs/registry.h"
#include "common/rng.h"

namespace dfc::actor {
namespace {

constexpr char kCube[] = "cube-single-play-singletask-task2-v0";

// What a RecordingPolicy saw (the test owns it: the rollouts destroy their policies).
struct Record {
  std::vector<std::vector<float>> seen;
  std::vector<double> draws;
};

// A constant action; records every observation it is asked about and the first noise draw of
// each call, so a test can tell where each rollout started and which stream it drew from.
class RecordingPolicy final : public Policy {
 public:
  RecordingPolicy(int obs_dim, std::vector<float> action, Record* record)
      : obs_dim_(obs_dim), action_(std::move(action)), record_(record) {}
  int obs_dim() const override { return obs_dim_; }
  int action_dim() const override { return static_cast<int>(action_.size()); }
  void Act(const float* obs, float* action, Rng& rng) override {
    record_->seen.emplace_back(obs, obs + obs_dim_);
    record_->draws.push_back(rng.UniformDouble());
    for (std::size_t i = 0; i < action_.size(); ++i) action[i] = action_[i];
  }

 private:
  int obs_dim_;
  std::vector<float> action_;
  Record* record_;
};

// Walks +x along the risky maze's top corridor with a random sideways push: how long it stays
// on the risky cells, and so how many penalties it draws, varies with the noise.
class NoisyRightPolicy final : public Policy {
 public:
  int obs_dim() const override { return 2; }
  int action_dim() const override { return 2; }
  void Act(const float*, float* action, Rng& rng) override {
    action[0] = static_cast<float>(rng.Uniform(0.0, 1.0));
    action[1] = static_cast<float>(rng.Uniform(-1.0, 1.0));
  }
};

TEST(RolloutReturnsFromResetTest, EveryRolloutStartsAtTheResetOfTheStartSeed) {
  const std::vector<float> first = {0.5f, -0.2f, 0.1f, 0.3f, 1.0f};
  Record p;
  int policies = 0;
  const ResetRolloutOptions o{.start_seed = 3,
                              .first_action = first,
                              .gamma = 0.99,
                              .rollouts = 3,
                              .seed = 11,
                              .threads = 1};
  auto mc =
      RolloutReturnsFromReset([] { return MakeEnv(kCube); },
                              [&]() -> StatusOr<std::unique_ptr<Policy>> {
                                ++policies;
                                return std::unique_ptr<Policy>(std::make_unique<RecordingPolicy>(
                                    28, std::vector<float>{0, 0, 0, 0, -1}, &p));
                              },
                              o);
  ASSERT_TRUE(mc.ok()) << mc.status().message();
  ASSERT_EQ(policies, 1);
  // The cube stays put, far from task 2's goal: each rollout runs to the time limit, the policy
  // asked on every step but the first.
  auto env = MakeEnv(kCube);
  ASSERT_TRUE(env.ok());
  const int t = (*env)->spec().max_episode_steps;
  ASSERT_EQ(mc->returns.size(), 3u);
  EXPECT_EQ(mc->truncated, 3);
  for (double g : mc->returns) EXPECT_NEAR(g, -(1 - std::pow(0.99, t)) / (1 - 0.99), 1e-9);
  ASSERT_EQ(p.seen.size(), 3u * (t - 1));
  // By hand: Reset(3), the first action; the policy's first observation is that step's.
  std::vector<float> obs(28), next(28);
  (*env)->Reset(3, obs.data());
  (*env)->Step(first.data(), next.data());
  for (int k = 0; k < 3; ++k) {
    const std::size_t begin = static_cast<std::size_t>(k) * (t - 1);
    EXPECT_EQ(p.seen[begin], next) << "rollout " << k << " did not start at Reset(3)";
    // The same state and actions: the same trajectory, step by step.
    for (int s = 0; s < t - 1; ++s) ASSERT_EQ(p.seen[begin + s], p.seen[s]) << k << " " << s;
    Rng expected(11 + k);
    EXPECT_EQ(p.draws[begin], expected.UniformDouble()) << "rollout " << k << "'s noise stream";
  }
}

TEST(RolloutReturnsFromResetTest, ReturnsDoNotDependOnTheThreadCount) {
  auto run = [](int threads) {
    const ResetRolloutOptions o{.start_seed = 5,
                                .first_action = {1, 0},
                                .gamma = 1.0,
                                .rollouts = 24,
                                .seed = 2,
                                .threads = threads};
    auto mc = RolloutReturnsFromReset(
        [] { return MakeEnv("pointmaze-risky-v0"); },
        []() -> StatusOr<std::unique_ptr<Policy>> {
          return std::unique_ptr<Policy>(std::make_unique<NoisyRightPolicy>());
        },
        o);
    EXPECT_TRUE(mc.ok()) << mc.status().message();
    return *mc;
  };
  const MonteCarloReturns one = run(1), two = run(2), three = run(3);
  ASSERT_EQ(one.returns.size(), 24u);
  EXPECT_GT(one.std, 1.0);  // the noise spreads the returns, so equality below says something
  EXPECT_EQ(one.returns, two.returns);
  EXPECT_EQ(one.returns, three.returns);
  EXPECT_EQ(one.truncated, two.truncated);
  EXPECT_EQ(one.mean, two.mean);
  EXPECT_EQ(one.std, three.std);
}

TEST(RolloutReturnsFromResetTest, RefusesAPolicyOfOtherDims) {
  auto mc = RolloutReturnsFromReset(
      [] { return MakeEnv(kCube); },
      []() -> StatusOr<std::unique_ptr<Policy>> {
        return std::unique_ptr<Policy>(std::make_unique<NoisyRightPolicy>());
      },
      {.first_action = {0, 0, 0, 0, 0}, .rollouts = 1});
  ASSERT_FALSE(mc.ok());
  EXPECT_NE(mc.status().message().find("the env takes observations of 28 values and actions of 5, "
                                       "the policy 2 and 2"),
            std::string::npos)
      << mc.status().message();
}

}  // namespace
}  // namespace dfc::actor
