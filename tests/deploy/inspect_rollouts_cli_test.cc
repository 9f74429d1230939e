// `dfc inspect --start-seed` as a user runs it on a manipulation checkpoint: the decision state
// is the env's reset, the action the checkpoint's policy's, the truth Monte Carlo rollouts from
// that reset (the right count, the same for 1 and 2 threads), W1 finite for both critics; and the
// refusals: an --obs that is not the reset's, a checkpoint whose env dfc does not simulate or
// that names none.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/checkpoint/checkpoint_io.h"
#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::testing::CommandResult;

constexpr char kEnv[] = "cube-single-play-singletask-task2-v0";

CommandResult RunDfc(const std::string& args) { return dfc::testing::RunCommand(DFC_BINARY, args); }

std::string Join(const std::vector<float>& v) {
  std::string s;
  char buffer[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buffer, sizeof(buffer), "%s%.9g", i == 0 ? "" : ",", v[i]);
    s += buffer;
  }
  return s;
}

// A copy of the run's latest checkpoint in `run_dir` whose config names `env` instead.
void CopyWithEnv(const std::string& from, const std::string& run_dir, const std::string& env) {
  auto ckpt = dfc::checkpoint::ReadCheckpoint(from);
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  std::string& config = *ckpt->mutable_config_text();
  const std::string old = std::string("env: \"") + kEnv + "\"";
  const std::size_t at = config.find(old);
  ASSERT_NE(at, std::string::npos) << config;
  config.replace(at, old.size(), env.empty() ? "" : "env: \"" + env + "\"");
  ASSERT_TRUE(dfc::checkpoint::WriteCheckpoint(*ckpt, run_dir).ok());
}

// One tiny DFC checkpoint on three generated cube-single play episodes, shared by the tests.
class InspectRolloutsCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new dfc::testing::ScopedTempDir();
    const std::string data = dir_->path() + "/cube.npz";
    const CommandResult gen = RunDfc("dataset generate --env cube-single-play-v0 --episodes 3 " +
                                     std::string("--episode-steps 200 --out ") + data);
    ASSERT_EQ(gen.exit_code, 0) << gen.output;
    run_ = dir_->path() + "/run";
    const CommandResult train = RunDfc(
        std::string("train --agent dfc --preset cpu-small --steps 50 --env ") + kEnv +
        " --dataset " + data +
        " --set eval_every=0 --set discount=0.9 --set hidden_dims=32 --set num_return_samples=8"
        " --set flow_steps=2 --set batch_size=32 --out " +
        run_);
    ASSERT_EQ(train.exit_code, 0) << train.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static dfc::testing::ScopedTempDir* dir_;
  static std::string run_;
};

dfc::testing::ScopedTempDir* InspectRolloutsCliTest::dir_ = nullptr;
std::string InspectRolloutsCliTest::run_;

TEST_F(InspectRolloutsCliTest, RollsOutFromTheResetWithThePolicysActionOnAnyThreadCount) {
  const std::string base = "inspect --checkpoint " + run_ +
                           " --start-seed 0 --action policy --rollouts 4 --json --threads ";
  const CommandResult one = RunDfc(base + "1");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const CommandResult two = RunDfc(base + "2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const auto j = nlohmann::json::parse(one.stdout_text);
  // The same rollouts whatever the thread count (the critics' own samples are fresh per call).
  EXPECT_EQ(j["truth"], nlohmann::json::parse(two.stdout_text)["truth"]);
  EXPECT_EQ(j["truth"]["samples"].get<int>(), 4);
  EXPECT_EQ(j["truth"]["source"].get<std::string>(),
            std::string("rollouts in ") + kEnv + " from its reset with seed 0");
  // Every step costs -1 until success, discounted by the checkpoint's gamma 0.9: a return lies
  // in [-(1 - 0.9^200) / 0.1, 0], i.e. above -10 (undiscounted it could reach -200).
  for (double q : j["truth"]["quantiles"].get<std::vector<double>>()) {
    EXPECT_GE(q, -10.0);
    EXPECT_LE(q, 0.0);
  }
  for (const char* w : {"main_to_truth", "flow_to_truth"}) {
    ASSERT_TRUE(j["w1"].contains(w)) << w;
    EXPECT_TRUE(std::isfinite(j["w1"][w].get<double>())) << w;
    EXPECT_GE(j["w1"][w].get<double>(), 0.0) << w;
  }
  // The state and the action it used: cube-single's 28 values, the arm's 5, in [-1, 1].
  const auto obs = j["obs"].get<std::vector<float>>();
  const auto action = j["action"].get<std::vector<float>>();
  ASSERT_EQ(obs.size(), 28u);
  ASSERT_EQ(action.size(), 5u);
  for (float a : action) EXPECT_LE(std::abs(a), 1.0f);
  EXPECT_EQ(j["start_seed"].get<int>(), 0);
  EXPECT_EQ(j["action_source"].get<std::string>(), "policy (noise seed 0)");
  // Another reset seed is another arm pose, where the policy acts otherwise; another noise seed
  // another action; the same command again picks the same action.
  const CommandResult other =
      RunDfc("inspect --checkpoint " + run_ + " --start-seed 1 --action policy --json");
  ASSERT_EQ(other.exit_code, 0) << other.output;
  const auto o = nlohmann::json::parse(other.stdout_text);
  EXPECT_NE(o["obs"].get<std::vector<float>>(), obs);
  EXPECT_NE(o["action"].get<std::vector<float>>(), action);
  const CommandResult noise = RunDfc("inspect --checkpoint " + run_ +
                                     " --start-seed 0 --action policy --action-seed 1 --json");
  ASSERT_EQ(noise.exit_code, 0) << noise.output;
  const auto n = nlohmann::json::parse(noise.stdout_text);
  EXPECT_NE(n["action"].get<std::vector<float>>(), action);
  EXPECT_EQ(n["action_source"].get<std::string>(), "policy (noise seed 1)");
  EXPECT_EQ(nlohmann::json::parse(two.stdout_text)["action"].get<std::vector<float>>(), action);

  // --obs equal to the reset's is accepted (with the action given by hand); the text output
  // names the state and the action.
  const CommandResult same = RunDfc("inspect --checkpoint " + run_ + " --start-seed 0 --obs " +
                                    Join(obs) + " --action " + Join(action));
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.stdout_text.find(std::string("state: ") + kEnv + " reset with seed 0, obs ("),
            std::string::npos)
      << same.stdout_text;
  EXPECT_NE(same.stdout_text.find("action: given, ("), std::string::npos) << same.stdout_text;
}

TEST_F(InspectRolloutsCliTest, RefusesAnObsThatIsNotTheResetsAndEnvsItCannotReset) {
  const auto j = nlohmann::json::parse(
      RunDfc("inspect --checkpoint " + run_ + " --start-seed 0 --action policy --json")
          .stdout_text);
  std::vector<float> obs = j["obs"].get<std::vector<float>>();
  obs[3] += 0.01f;
  const CommandResult moved = RunDfc("inspect --checkpoint " + run_ + " --start-seed 0 --obs " +
                                     Join(obs) + " --action policy --rollouts 2");
  EXPECT_EQ(moved.exit_code, 2);
  EXPECT_NE(moved.output.find("--obs[3] = "), std::string::npos) << moved.output;
  EXPECT_NE(moved.output.find("reset with seed 0 observes"), std::string::npos) << moved.output;
  EXPECT_NE(moved.output.find("drop --obs"), std::string::npos) << moved.output;
  const CommandResult short_obs =
      RunDfc("inspect --checkpoint " + run_ + " --start-seed 0 --obs 1,2 --action policy");
  EXPECT_EQ(short_obs.exit_code, 2);
  EXPECT_NE(short_obs.output.find("--obs has 2 values"), std::string::npos) << short_obs.output;
  // Neither a state nor a seed; an action that is not numbers.
  const CommandResult none = RunDfc("inspect --checkpoint " + run_ + " --action policy");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("--start-seed S"), std::string::npos) << none.output;
  const CommandResult word = RunDfc("inspect --checkpoint " + run_ + " --start-seed 0 --action up");
  EXPECT_EQ(word.exit_code, 2);
  EXPECT_NE(word.output.find("'up' is not a finite number"), std::string::npos) << word.output;

  // A checkpoint of a task dfc loads but does not simulate (D4RL's antmaze), and one whose
  // config names no env.
  const std::string d4rl = dir_->path() + "/d4rl", no_env = dir_->path() + "/no_env";
  CopyWithEnv(run_, d4rl, "antmaze-umaze-v0");
  CopyWithEnv(run_, no_env, "");
  const CommandResult unsimulated =
      RunDfc("inspect --checkpoint " + d4rl + " --start-seed 0 --action policy --rollouts 2");
  EXPECT_EQ(unsimulated.exit_code, 2);
  EXPECT_NE(unsimulated.output.find("--start-seed needs a checkpoint whose env dfc simulates"),
            std::string::npos)
      << unsimulated.output;
  EXPECT_NE(unsimulated.output.find("antmaze-umaze-v0"), std::string::npos) << unsimulated.output;
  const CommandResult unnamed =
      RunDfc("inspect --checkpoint " + no_env + " --start-seed 0 --action policy");
  EXPECT_EQ(unnamed.exit_code, 2);
  EXPECT_NE(unnamed.output.find("--start-seed: the checkpoint's config names no env"),
            std::string::npos)
      << unnamed.output;
}

}  // namespace
