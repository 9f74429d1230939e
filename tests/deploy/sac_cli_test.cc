// SAC online from scratch through the commands a user runs: `dfc launch --agent sac` on ant-xy-v0
// with no dataset starts an empty replay, waits for online_warmup transitions before the first
// gradient step, trains the Gaussian actor the actors act with, and evaluates it; `dfc
// export-policy` writes its policy file, and `dfc eval --policy` and `dfc eval --checkpoint`
// evaluate the same deterministic policy to the same numbers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tests/integration/run_files.h"
#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace dfc {
namespace {

using testing::RunCommand;

TEST(SacCliTest, LaunchTrainsSacOnlineFromScratchAndItsPolicyFileEvaluatesAsItsCheckpoint) {
  dfc::testing::ScopedTempDir dir;
  const std::string run = dir.File("run");
  constexpr int kWarmup = 200, kSteps = 300, kPrefetch = 4;
  const auto launch = RunCommand(
      DFC_BINARY, std::string("launch --env ant-xy-v0 --agent sac --set hidden_dims=32,32") +
                      " --set batch_size=16 --set eval_every=150 --set eval_episodes=1" +
                      " --set online_warmup=" + std::to_string(kWarmup) +
                      " --actors 1 --online-steps " + std::to_string(kSteps) + " --prefetch " +
                      std::to_string(kPrefetch) + " --tag sac-cli-" + std::to_string(getpid()) +
                      " --domain " + std::to_string(20 + getpid() % 200) + " --out " + run);
  ASSERT_EQ(launch.exit_code, 0) << launch.output;
  EXPECT_NE(launch.output.find("online from scratch"), std::string::npos) << launch.output;
  EXPECT_NE(launch.output.find("Gaussian noise std 0"), std::string::npos) << launch.output;

  // The replay started empty and held the learner back until the warmup was in.
  const std::string replay_log = testing::Slurp(run + "/logs/replay.log");
  EXPECT_EQ(replay_log.find("offline transitions"), std::string::npos) << replay_log;
  const auto c = testing::ReplayCounters(run + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << replay_log;
  EXPECT_EQ(c.at("rejected"), 0);
  EXPECT_GE(c.at("limiter_inserts"), kWarmup + kSteps - 16 - kPrefetch);

  // SAC's losses and its learned temperature are logged; the evaluations ran online.
  const auto metrics = testing::ReadCsv(run + "/metrics.csv");
  ASSERT_FALSE(metrics.rows.empty()) << testing::Slurp(run + "/metrics.csv");
  const double alpha = metrics.At(metrics.rows.size() - 1, "alpha");
  EXPECT_GT(alpha, 0.0);
  EXPECT_LT(alpha, 1.0);  // it starts at 1 and falls while the entropy is above its target
  const auto eval = testing::ReadCsv(run + "/eval.csv");
  ASSERT_GE(eval.rows.size(), 2u) << testing::Slurp(run + "/eval.csv");
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "step"), kSteps);

  const std::string policy = dir.File("walker.dfcpol");
  const auto exported =
      RunCommand(DFC_BINARY, "export-policy --checkpoint " + run + " --out " + policy);
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  EXPECT_NE(exported.stdout_text.find("gaussian policy of sac (step 300)"), std::string::npos)
      << exported.stdout_text;
  const auto by_file =
      RunCommand(DFC_BINARY, "eval --policy " + policy + " --episodes 2 --seed 3 --json");
  const auto by_run =
      RunCommand(DFC_BINARY, "eval --checkpoint " + run + " --episodes 2 --seed 3 --json");
  ASSERT_EQ(by_file.exit_code, 0) << by_file.output;
  ASSERT_EQ(by_run.exit_code, 0) << by_run.output;
  const auto a = nlohmann::json::parse(by_file.stdout_text);
  const auto b = nlohmann::json::parse(by_run.stdout_text);
  EXPECT_EQ(a["env"], "ant-xy-v0");
  EXPECT_EQ(a["return_mean"], b["return_mean"]);
  EXPECT_EQ(a["length_mean"], b["length_mean"]);

  const auto neither = RunCommand(DFC_BINARY, "eval --episodes 1");
  EXPECT_EQ(neither.exit_code, 2);
  EXPECT_NE(neither.output.find("--checkpoint RUN or --policy FILE"), std::string::npos);
}

}  // namespace
}  // namespace dfc
