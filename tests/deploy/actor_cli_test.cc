// The simulated-task commands as a user runs them: `dfc dataset generate` (deterministic for a
// seed, readable by `dfc dataset info`), `dfc eval` on a checkpoint trained by `dfc train` (JSON
// fields, trajectories file, wrong env refused), `dfc train` evaluating in the env (eval.csv),
// and `dfc bench env --json`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::testing::CommandResult;

CommandResult RunDfc(const std::string& args) { return dfc::testing::RunCommand(DFC_BINARY, args); }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ActorCliTest, HelpOnTheSimulatedTaskCommands) {
  for (const char* args : {"dataset generate --help", "eval --help", "bench env --help"}) {
    const CommandResult run = RunDfc(args);
    EXPECT_EQ(run.exit_code, 0) << args;
    EXPECT_NE(run.stdout_text.find("Usage: dfc"), std::string::npos) << args;
  }
}

TEST(ActorCliTest, GenerateIsDeterministicAndReadable) {
  dfc::testing::ScopedTempDir dir;
  const std::string a = dir.path() + "/a.npz", b = dir.path() + "/b.npz", c = dir.path() + "/c.npz";
  const std::string base = "dataset generate --env pointmaze-large-navigate-v0 --episodes 3 ";
  ASSERT_EQ(RunDfc(base + "--seed 4 --threads 1 --out " + a).exit_code, 0);
  ASSERT_EQ(RunDfc(base + "--seed 4 --threads 2 --out " + b).exit_code, 0);
  ASSERT_EQ(RunDfc(base + "--seed 5 --out " + c).exit_code, 0);
  EXPECT_EQ(Slurp(a), Slurp(b));
  EXPECT_NE(Slurp(a), Slurp(c));
  const CommandResult info =
      RunDfc("dataset info " + a + " --env pointmaze-large-navigate-singletask-task1-v0 --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const auto j = nlohmann::json::parse(info.stdout_text);
  EXPECT_EQ(j.at("format"), "ogbench_npz");
  EXPECT_EQ(j.at("transitions"), 3000);
  EXPECT_EQ(j.at("episodes"), 3);
  EXPECT_EQ(j.at("obs_dim"), 2);

  const CommandResult bad = RunDfc("dataset generate --env pointmaze-huge-v0 --out " + a);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("pointmaze-tworoute-v0"), std::string::npos) << bad.output;
}

// `dfc dataset generate` killed between writing its file and renaming it into place (the
// DFC_TEST_KILL_BEFORE_RENAME hook of common/atomic_file.h) leaves the previous dataset whole
// under --out; run to the end, it replaces it.
TEST(ActorCliTest, GenerateKilledBeforeRenameLeavesThePreviousFile) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/data.npz";
  const std::string base =
      "dataset generate --env pointmaze-medium-navigate-v0 --episodes 2 --episode-steps 20 "
      "--threads 1 --out " +
      out;
  ASSERT_EQ(RunDfc(base + " --seed 1").exit_code, 0);
  const std::string old_bytes = Slurp(out);
  const CommandResult killed = dfc::testing::RunCommand(DFC_BINARY, base + " --seed 2",
                                                        "env DFC_TEST_KILL_BEFORE_RENAME=data.npz");
  // SIGKILL: -1 when the shell exec'd dfc, 128 + 9 when the shell reports it.
  EXPECT_TRUE(killed.exit_code == -1 || killed.exit_code == 137) << killed.exit_code << "\n"
                                                                 << killed.output;
  EXPECT_EQ(killed.output.find("wrote"), std::string::npos) << killed.output;
  EXPECT_TRUE(Slurp(out) == old_bytes) << "the killed run changed " << out;
  const CommandResult info =
      RunDfc("dataset info " + out + " --env pointmaze-medium-navigate-singletask-task1-v0 --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.stdout_text).at("episodes"), 2);

  ASSERT_EQ(RunDfc(base + " --seed 2").exit_code, 0);
  EXPECT_NE(Slurp(out), old_bytes);
}

TEST(ActorCliTest, TrainEvaluatesInTheEnvAndEvalReadsTheCheckpoint) {
  dfc::testing::ScopedTempDir dir;
  const std::string data = dir.path() + "/pointmaze-tworoute-v0.npz";
  ASSERT_EQ(
      RunDfc("dataset generate --env pointmaze-tworoute-v0 --episodes 4 --out " + data).exit_code,
      0);
  const std::string run = dir.path() + "/run";
  const CommandResult train =
      RunDfc("train --agent fql --dataset " + data +
             " --env pointmaze-tworoute-v0 --steps 40 --set hidden_dims=16,16 --set batch_size=16"
             " --set eval_every=20 --set eval_episodes=2 --out " +
             run);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  // Two evaluations (steps 20 and 40) in eval.csv, with the documented columns.
  std::istringstream csv(Slurp(run + "/eval.csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("step,wall_s,success,success_std,return_mean,return_std", 0), 0u)
      << header;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);

  const std::string traj = dir.path() + "/traj.npz";
  const CommandResult eval =
      RunDfc("eval --checkpoint " + run + " --episodes 3 --json --trajectories " + traj);
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const auto j = nlohmann::json::parse(eval.stdout_text);
  EXPECT_EQ(j.at("env"), "pointmaze-tworoute-v0");  // from the run's config
  EXPECT_EQ(j.at("episodes"), 3);
  EXPECT_EQ(j.at("step"), 40);
  for (const char* key : {"success", "success_std", "return_mean", "return_std", "length_mean"})
    EXPECT_TRUE(j.at(key).is_number()) << key;
  EXPECT_GE(j.at("success").get<double>(), 0.0);
  EXPECT_LE(j.at("success").get<double>(), 100.0);
  // It acts in the actors' precision (the run's: fp32 here) and says which; asked for bf16 on a
  // set without it (DFC_KERNELS=avx2), it runs fp32 and says so once.
  const std::string precision = j.at("precision").get<std::string>();
  EXPECT_EQ(precision.size() - precision.rfind(" / fp32"), 7u) << precision;
  const CommandResult bf16 = dfc::testing::RunCommand(
      DFC_BINARY,
      "eval --checkpoint " + run + " --episodes 1 --json --matmul-precision bf16_inference",
      "DFC_KERNELS=avx2");
  ASSERT_EQ(bf16.exit_code, 0) << bf16.output;
  EXPECT_EQ(nlohmann::json::parse(bf16.stdout_text)
                .at("precision")
                .get<std::string>()
                .rfind("avx2 / fp32 (bf16_inference requested;", 0),
            0u)
      << bf16.stdout_text;
  EXPECT_NE(bf16.output.find("eval: matmul_precision: bf16_inference requested, but the kernel "
                             "set avx2 has no bf16 dot products"),
            std::string::npos)
      << bf16.output;
  const CommandResult info = RunDfc("dataset info " + traj + " --env pointmaze-tworoute-v0 --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.stdout_text).at("episodes"), 3);

  // An env with other dims than the agent's is refused with a usage error that says why.
  const CommandResult wrong = RunDfc("eval --checkpoint " + run + " --env antmaze-large-play-v2");
  EXPECT_EQ(wrong.exit_code, 2);
  const CommandResult missing = RunDfc("eval --checkpoint " + dir.path() + "/nothing");
  EXPECT_EQ(missing.exit_code, 1);
}

// Every case, for the point maze and the ant: the parts (mj_step, the policy's forward pass)
// and the env steps with their cost against those parts.
TEST(ActorCliTest, BenchEnvJsonHasEveryCase) {
  for (const char* env : {"pointmaze-medium-navigate-singletask-task1-v0",
                          "antmaze-large-navigate-v0", "ant-xy-v0"}) {
    SCOPED_TRACE(env);
    const CommandResult run = RunDfc(std::string("bench env --json --seconds 0.05 --env ") + env);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    std::istringstream lines(run.stdout_text);
    std::string line;
    std::set<std::string> cases;
    while (std::getline(lines, line)) {
      const auto j = nlohmann::json::parse(line);
      cases.insert(j.at("case").get<std::string>());
      EXPECT_EQ(j.at("env"), env);
      EXPECT_EQ(j.at("substeps"), 5);
      EXPECT_GT(j.at("steps_per_s_1t").get<double>(), 0.0) << line;
      EXPECT_GT(j.at("steps_per_s_2t").get<double>(), 0.0) << line;
      EXPECT_GT(j.at("cost_vs_parts").get<double>(), 0.0) << line;
    }
    EXPECT_EQ(cases, (std::set<std::string>{"mj_step", "policy[256x2]", "policy[512x4]", "env_step",
                                            "env_step+policy[256x2]", "env_step+policy[512x4]"}));
  }
  EXPECT_EQ(RunDfc("bench env --env antmaze-nowhere-v2").exit_code, 2);
}

}  // namespace
