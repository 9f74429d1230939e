// The acting path: actor::OneStepPolicy built from a learner's exported weights acts exactly as
// the learner's own Act; episodes and evaluations follow the env's results; trajectories written
// by an evaluation read back through the dataset loader as exactly the episodes' transitions.
#include "actor/rollout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/experts/maze_oracle.h"
#include "actor/one_step_policy.h"
#include "learner/agents/agent.h"
#include "learner/policy_export.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/constant_policy.h"
#include "tests/support/temp_dir.h"

namespace dfc::actor {
namespace {

learner::AgentOptions PolicyOptions() {
  learner::AgentOptions o;
  o.agent = "fql";
  o.obs_dim = 2;
  o.action_dim = 2;
  o.hidden = {32, 32};
  o.batch_size = 8;
  o.seed = 9;
  return o;
}

// The noiseless BFS expert toward the task's goal, as a Policy.
class OraclePolicy final : public Policy {
 public:
  explicit OraclePolicy(const PointMazeEnv& env) : oracle_(env.grid()) {
    oracle_.SetGoal(env.maze().goal);
  }
  int obs_dim() const override { return 2; }
  int action_dim() const override { return 2; }
  void Act(const float* obs, float* action, Rng&) override {
    const auto d = oracle_.Direction({obs[0], obs[1]});
    action[0] = static_cast<float>(d[0]);
    action[1] = static_cast<float>(d[1]);
  }

 private:
  MazeOracle oracle_;
};

using testing::ConstantPolicy;

TEST(OneStepPolicyTest, ActsExactlyAsTheLearnerWithTheSameWeightsAndNoise) {
  const learner::AgentOptions o = PolicyOptions();
  auto agent = learner::MakeAgent(o);
  ASSERT_TRUE(agent.ok());
  auto weights = learner::ExportPolicy(**agent);
  ASSERT_TRUE(weights.ok()) << weights.status().message();
  OneStepPolicy policy(o.obs_dim, o.action_dim, learner::ActingPolicySpec(o));
  ASSERT_EQ(policy.weight_count(), weights->weights.size());
  ASSERT_TRUE(policy.SetWeights(weights->weights.data(), weights->weights.size()).ok());
  // The learner's Act draws its noise from the agent's rng; give ours a copy of that stream.
  Rng ours = (*agent)->rng();
  for (int t = 0; t < 20; ++t) {
    const float obs[2] = {float(0.3 * t - 2), float(1.5 - 0.1 * t)};
    float mine[2], theirs[2];
    policy.Act(obs, mine, ours);
    (*agent)->Act(obs, 1, theirs);
    EXPECT_EQ(mine[0], theirs[0]) << t;
    EXPECT_EQ(mine[1], theirs[1]) << t;
    EXPECT_LE(std::abs(mine[0]), 1.0f);
  }
}

TEST(OneStepPolicyTest, RefusesWrongSizesAndNonFiniteWeightsKeepingTheOldOnes) {
  const learner::AgentOptions o = PolicyOptions();
  OneStepPolicy policy(o.obs_dim, o.action_dim, learner::ActingPolicySpec(o));
  std::vector<float> w(policy.weight_count(), 0.01f);
  ASSERT_TRUE(policy.SetWeights(w.data(), w.size()).ok());
  Rng a(1), b(1);
  const float obs[2] = {1, 2};
  float before[2], after[2];
  policy.Act(obs, before, a);
  const Status wrong = policy.SetWeights(w.data(), w.size() - 1);
  EXPECT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find(std::to_string(w.size())), std::string::npos);
  w[5] = std::nanf("");
  const Status nan = policy.SetWeights(w.data(), w.size());
  EXPECT_FALSE(nan.ok());
  EXPECT_NE(nan.message().find("not finite"), std::string::npos);
  policy.Act(obs, after, b);
  EXPECT_EQ(before[0], after[0]);
}

TEST(OneStepPolicyTest, ActAllocatesNothing) {
  const learner::AgentOptions o = PolicyOptions();
  OneStepPolicy policy(o.obs_dim, o.action_dim, learner::ActingPolicySpec(o));
  Rng rng(2);
  const float obs[2] = {0, 0};
  float action[2];
  policy.Act(obs, action, rng);
  testing::ScopedAllocCounter counter;
  for (int i = 0; i < 100; ++i) policy.Act(obs, action, rng);
  EXPECT_EQ(counter.count(), 0);
}

TEST(RolloutTest, EpisodeEndsOnSuccessWithTheEnvsReturn) {
  auto env = MakeMazeEnv("pointmaze-medium-navigate-singletask-task3-v0");  // (5,3) -> (4,2)
  ASSERT_TRUE(env.ok());
  OraclePolicy expert(**env);
  Rng rng(0);
  const EpisodeResult r = RunEpisode(**env, expert, 1, rng, 0.0);
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_DOUBLE_EQ(r.episode_return, -(r.length - 1.0));  // -1 per step, 0 on the last
}

// A policy of any dims that always takes one action.
class FixedActionPolicy final : public Policy {
 public:
  FixedActionPolicy(int obs_dim, int action_dim, float a) : obs_dim_(obs_dim), a_(action_dim, a) {}
  int obs_dim() const override { return obs_dim_; }
  int action_dim() const override { return static_cast<int>(a_.size()); }
  void Act(const float*, float* action, Rng&) override {
    for (std::size_t i = 0; i < a_.size(); ++i) action[i] = a_[i];
  }

 private:
  int obs_dim_;
  std::vector<float> a_;
};

// The widest env, puzzle-4x4 (obs 83), evaluates, and its trajectories (no button states; the
// env's own rewards) read back.
TEST(RolloutTest, PuzzleFourByFourEvaluatesAndItsTrajectoriesLoad) {
  const std::string name = "puzzle-4x4-play-singletask-task4-v0";
  auto env = MakeEnv(name);
  ASSERT_TRUE(env.ok()) << env.status().message();
  ASSERT_EQ((*env)->spec().obs_dim, 83);
  FixedActionPolicy up(83, 5, 0.0f);
  replay::OgbenchEpisodes traj;
  const EvalSummary s = Evaluate(**env, up, 1, 3, &traj);
  EXPECT_EQ(s.episodes, 1);
  EXPECT_EQ(s.mean_length, 500.0);
  ASSERT_EQ(traj.rows(), 501);
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/traj.npz";
  ASSERT_TRUE(replay::SaveOgbenchNpz(path, traj).ok());
  auto d = replay::LoadDataset(path, name);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->size(), 500);
  EXPECT_EQ(d->obs_dim, 83);
  double ret = 0;
  for (float r : d->rewards) ret += r;
  EXPECT_DOUBLE_EQ(ret, s.mean_return);
}

TEST(RolloutTest, EvaluateSummarisesSuccessAndWritesLoadableTrajectories) {
  const std::string name = "pointmaze-medium-navigate-singletask-task3-v0";
  auto env = MakeMazeEnv(name);
  ASSERT_TRUE(env.ok());
  ConstantPolicy right(1.0f, 0.0f);  // never reaches the goal: every episode times out
  replay::OgbenchEpisodes traj;
  const EvalSummary s = Evaluate(**env, right, 3, 10, &traj);
  EXPECT_EQ(s.episodes, 3);
  EXPECT_EQ(s.success, 0.0);
  EXPECT_DOUBLE_EQ(s.mean_return, -1000.0);
  EXPECT_DOUBLE_EQ(s.mean_length, 1000.0);
  ASSERT_EQ(traj.rows(), 3 * 1001);  // each episode's steps plus its final observation
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/traj.npz";
  ASSERT_TRUE(replay::SaveOgbenchNpz(path, traj).ok());
  auto d = replay::LoadDataset(path, name);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->size(), 3 * 1000);
  double ends = 0;
  for (float t : d->terminals) ends += t;
  EXPECT_EQ(ends, 3);

  OraclePolicy expert(**env);
  const EvalSummary good = Evaluate(**env, expert, 4, 10);
  EXPECT_EQ(good.success, 100.0);
  EXPECT_EQ(good.success_std, 0.0);
  EXPECT_GT(good.mean_return, -200.0);
}

TEST(RolloutTest, ExplorationNoiseChangesActionsButNotTheEnvsSeedStream) {
  auto env = MakeMazeEnv("pointmaze-large-navigate-v0");
  ASSERT_TRUE(env.ok());
  ConstantPolicy still(0.0f, 0.0f);
  std::vector<float> moved;
  Rng rng(3);
  RunEpisode(**env, still, 5, rng, 0.3,
             [&](const float*, const float* action, const StepResult&, const float*) {
               moved.push_back(action[0]);
             });
  ASSERT_EQ(moved.size(), 1000u);
  double sq = 0;
  for (float a : moved) sq += a * a;
  EXPECT_NEAR(std::sqrt(sq / moved.size()), 0.3, 0.03);  // N(0, 0.3^2) added to 0
}

// Evaluation episodes never get exploration noise: Evaluate, the path every evaluation takes (the
// actors' requests, dfc eval), gives exactly the noise-free episodes, where the same episodes with
// the DFC table's noise (0.3) come out differently.
TEST(RolloutTest, EvaluationEpisodesNeverGetExplorationNoise) {
  auto env = MakeMazeEnv("pointmaze-medium-navigate-singletask-task3-v0");
  ASSERT_TRUE(env.ok());
  OraclePolicy expert(**env);
  const int episodes = 4;
  const std::uint64_t seed = 10;
  const EvalSummary eval = Evaluate(**env, expert, episodes, seed);
  ASSERT_EQ(eval.results.size(), static_cast<std::size_t>(episodes));
  int differ_with_noise = 0;
  for (int e = 0; e < episodes; ++e) {
    Rng rng(1);
    const EpisodeResult clean = RunEpisode(**env, expert, seed + e, rng, 0.0);
    const EpisodeResult noisy = RunEpisode(**env, expert, seed + e, rng, 0.3);
    EXPECT_EQ(eval.results[e].length, clean.length) << e;
    EXPECT_DOUBLE_EQ(eval.results[e].episode_return, clean.episode_return) << e;
    differ_with_noise += noisy.length != clean.length ? 1 : 0;
  }
  EXPECT_GT(differ_with_noise, 0) << "noise 0.3 should change some episode (the check's control)";
}

}  // namespace
}  // namespace dfc::actor
