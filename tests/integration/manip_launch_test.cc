// `dfc launch` on a manipulation task as a user starts it (slow label): FQL at cpu-small on a
// small generated cube-single play dataset, offline then online with 2 actors stepping the arm,
// real processes over Cyclone DDS on loopback. The actors insert, the replay rejects nothing, and
// evaluations arrive from both phases.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/integration/launch_process.h"
#include "tests/integration/run_files.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using dfc::testing::CsvRows;
using dfc::testing::Launch;
using dfc::testing::ReadCsv;
using dfc::testing::ReplayCounters;
using dfc::testing::Slurp;
using dfc::testing::UniqueDomain;
using dfc::testing::WaitExit;

TEST(ManipLaunchTest, CubeSingleFqlWithTwoActors) {
  dfc::testing::ScopedTempDir dir;
  const std::string data = dir.path() + "/cube-single-play-v0.npz";
  const std::string dfc = DFC_BINARY;
  ASSERT_EQ(std::system((dfc +
                         " dataset generate --env cube-single-play-v0 --episodes 4 "
                         "--episode-steps 200 --out " +
                         data + " > " + dir.path() + "/generate.log 2>&1")
                            .c_str()),
            0)
      << Slurp(dir.path() + "/generate.log");
  const std::string out = dir.path() + "/run";
  const std::string args =
      "--env cube-single-play-singletask-task2-v0 --agent fql --preset cpu-small --dataset " +
      data +
      " --set batch_size=64 --set eval_every=200 --set eval_episodes=2 --set "
      "checkpoint_every=200 --actors 2 --offline-steps 200 --online-steps 400 --domain " +
      std::to_string(UniqueDomain()) + " --out " + out;
  const pid_t pid = Launch(args, dir.path() + "/launch.log");
  ASSERT_EQ(WaitExit(pid, 420), 0) << Slurp(dir.path() + "/launch.log");
  const std::string log = Slurp(dir.path() + "/launch.log");
  EXPECT_NE(log.find("before online fine-tuning (step 200): success"), std::string::npos) << log;
  EXPECT_NE(log.find("after online fine-tuning  (step 600): success"), std::string::npos) << log;
  for (const char* f : {"/logs/actor-0.log", "/logs/actor-1.log", "/eval.csv"}) {
    EXPECT_TRUE(fs::exists(out + f)) << f;
  }
  const CsvRows eval = ReadCsv(out + "/eval.csv");
  ASSERT_GE(eval.rows.size(), 2u) << Slurp(out + "/eval.csv");
  EXPECT_EQ(eval.At(0, "online"), 0);
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "online"), 1);
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "step"), 600);
  const auto c = ReplayCounters(out + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << Slurp(out + "/logs/replay.log");
  EXPECT_EQ(c.at("rejected"), 0);
  EXPECT_EQ(c.at("duplicates"), 0);
  EXPECT_GE(c.at("limiter_inserts"), 400 - 16 - 2 * 64);  // the actors' transitions arrived
}

}  // namespace
