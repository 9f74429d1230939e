// `dfc dataset generate` for the manipulation tasks as a user runs it: OGBench's npz layout and
// its -val file, the same bytes for 1 and 2 threads, readable by `dfc dataset info` (the OGBench
// loader with the singletask relabel) with the scene's dims; the wrong --kind refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/files.h"
#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::testing::CommandResult;
using dfc::testing::ReadWholeFile;

CommandResult RunDfc(const std::string& args) { return dfc::testing::RunCommand(DFC_BINARY, args); }

TEST(ManipCliTest, GenerateWritesTrainAndValDeterministicallyAndInfoReadsThem) {
  dfc::testing::ScopedTempDir dir;
  const std::string a = dir.path() + "/a.npz", b = dir.path() + "/b.npz", c = dir.path() + "/c.npz";
  const std::string base =
      "dataset generate --env cube-single-play-v0 --episodes 10 --episode-steps 40 ";
  const CommandResult run = RunDfc(base + "--seed 4 --threads 1 --out " + a);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("play data (plan oracle), 10 + 1 val episodes x 40 steps"),
            std::string::npos)
      << run.output;
  ASSERT_EQ(RunDfc(base + "--seed 4 --threads 2 --out " + b).exit_code, 0);
  ASSERT_EQ(RunDfc(base + "--seed 5 --out " + c).exit_code, 0);
  EXPECT_EQ(ReadWholeFile(a), ReadWholeFile(b));
  EXPECT_EQ(ReadWholeFile(dir.path() + "/a-val.npz"), ReadWholeFile(dir.path() + "/b-val.npz"));
  EXPECT_NE(ReadWholeFile(a), ReadWholeFile(c));
  EXPECT_NE(ReadWholeFile(a), ReadWholeFile(dir.path() + "/a-val.npz"));

  // The singletask name reads the play file with task 2's relabel: one cube, so the reward is
  // 0 or -1 per row.
  const CommandResult info =
      RunDfc("dataset info " + a + " --env cube-single-play-singletask-task2-v0 --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const auto j = nlohmann::json::parse(info.stdout_text);
  EXPECT_EQ(j.at("format"), "ogbench_npz");
  EXPECT_EQ(j.at("episodes"), 10);
  EXPECT_EQ(j.at("transitions"), 10 * 39);  // the last row of each episode has no successor
  EXPECT_EQ(j.at("obs_dim"), 28);
  EXPECT_EQ(j.at("action_dim"), 5);
  const CommandResult val = RunDfc("dataset info " + dir.path() +
                                   "/a-val.npz --env cube-single-play-singletask-task2-v0 --json");
  ASSERT_EQ(val.exit_code, 0) << val.output;
  EXPECT_EQ(nlohmann::json::parse(val.stdout_text).at("episodes"), 1);
}

TEST(ManipCliTest, NoisyKindAndRefusals) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/n.npz";
  const CommandResult noisy = RunDfc(
      "dataset generate --env cube-double-play-singletask-task1-v0 --kind noisy --episodes 2 "
      "--episode-steps 30 --out " +
      out);
  ASSERT_EQ(noisy.exit_code, 0) << noisy.output;
  EXPECT_NE(noisy.output.find("cube-double-noisy-v0: noisy data (Markov oracle)"),
            std::string::npos)
      << noisy.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/n-val.npz"));  // 2 / 10 = 0 episodes
  const CommandResult info =
      RunDfc("dataset info " + out + " --env cube-double-noisy-singletask-task1-v0 --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.stdout_text).at("obs_dim"), 37);

  const CommandResult kind =
      RunDfc("dataset generate --env cube-single-play-v0 --kind navigate --out " + out);
  EXPECT_EQ(kind.exit_code, 2);
  EXPECT_NE(kind.output.find("play or noisy"), std::string::npos) << kind.output;
  const CommandResult maze =
      RunDfc("dataset generate --env pointmaze-medium-navigate-v0 --kind play --out " + out);
  EXPECT_EQ(maze.exit_code, 2);
  EXPECT_NE(maze.output.find("navigate, stitch or task"), std::string::npos) << maze.output;
}

}  // namespace

// --out's folder is made before collecting (a user's `--out data/x.npz` in a fresh checkout), and
// one that cannot be made fails before any episode is collected.
TEST(ManipCliTest, GenerateMakesTheOutputFolderOrFailsBeforeCollecting) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/data/nested/x.npz";
  const CommandResult run = RunDfc(
      "dataset generate --env cube-single-play-v0 --episodes 1 --episode-steps 10 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(std::filesystem::exists(out));
  // A tenth of one episode rounds to none: no -val file.
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/data/nested/x-val.npz"));

  { std::ofstream(dir.path() + "/file") << "not a folder"; }
  const CommandResult bad = RunDfc(
      "dataset generate --env pointmaze-medium-navigate-v0 --episodes 1 --episode-steps 10 "
      "--out " +
      dir.path() + "/file/x.npz");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("cannot create its folder"), std::string::npos) << bad.output;
  EXPECT_EQ(bad.output.find("episodes 1/1"), std::string::npos) << bad.output;
}
