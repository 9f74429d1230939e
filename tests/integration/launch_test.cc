// Multi-process runs as a user starts them: `dfc launch` with a replay, a learner and actors as
// real processes over Cyclone DDS on loopback, each test with its own domain and tag, in bounded
// time. Covers the end-to-end protocol (weights, transitions, the rate limiter's ratio,
// evaluations), a SIGKILLed actor (restarted with a new incarnation; nothing stalls, nothing is
// counted twice), a SIGKILLed replay (restored from its snapshot; sampling resumes), a SIGKILLed
// learner (resumed from its checkpoint; versions keep increasing), and two runs side by side that
// never see each other.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/cpu_cores.h"
#include "tests/integration/launch_process.h"
#include "tests/integration/run_files.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using dfc::testing::CsvRows;
using dfc::testing::FindProcess;
using dfc::testing::Job;
using dfc::testing::Launch;
using dfc::testing::ReadCsv;
using dfc::testing::ReplayCounters;
using dfc::testing::Slurp;
using dfc::testing::UniqueDomain;
using dfc::testing::WaitExit;
using dfc::testing::WaitFor;

TEST(LaunchTest, OfflineToOnlineEndToEnd) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  // An O2O alpha of its own (a task preset's o2o_alpha, as humanoidmaze-medium's 100).
  const pid_t pid = Launch(Job(out, UniqueDomain(), 2, 300, 600, "--set o2o_alpha=77"),
                           dir.path() + "/launch.log");
  ASSERT_EQ(WaitExit(pid, 240), 0) << Slurp(dir.path() + "/launch.log");
  const std::string log = Slurp(dir.path() + "/launch.log");
  // The plan, with where each number came from; FQL's actors add no noise.
  EXPECT_NE(log.find("300 offline steps (--offline-steps), 600 online (--online-steps), alpha 77 "
                     "in both phases (config o2o_alpha; offline runs use 10)"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("actors explore with Gaussian noise std 0 (the default for fql)"),
            std::string::npos)
      << log;
  // The learner trained both phases with that alpha (its effective config).
  EXPECT_NE(Slurp(out + "/config.txt").find("  alpha: 77\n"), std::string::npos)
      << Slurp(out + "/config.txt");
  EXPECT_NE(log.find("before online fine-tuning (step 300): success"), std::string::npos) << log;
  EXPECT_NE(log.find("after online fine-tuning  (step 900): success"), std::string::npos) << log;
  // The recipe for DDS tools: printed, and kept in the run for `source`.
  EXPECT_NE(log.find("DDS tools join with"), std::string::npos) << log;
  EXPECT_EQ(Slurp(out + "/dds-env.sh").rfind("export CYCLONEDDS_URI='", 0), 0u);
  for (const char* f : {"/logs/replay.log", "/logs/learner.log", "/logs/actor-0.log",
                        "/logs/actor-1.log", "/config.txt", "/metrics.csv", "/replay.dfcsnap"}) {
    EXPECT_TRUE(fs::exists(out + f)) << f;
  }
  // Evaluations came back at the switch (offline) and during / after the online phase.
  const CsvRows eval = ReadCsv(out + "/eval.csv");
  ASSERT_EQ(eval.rows.size(), 3u) << Slurp(out + "/eval.csv");
  EXPECT_EQ(eval.At(0, "step"), 300);
  EXPECT_EQ(eval.At(0, "online"), 0);
  EXPECT_EQ(eval.At(2, "step"), 900);
  EXPECT_EQ(eval.At(2, "online"), 1);
  EXPECT_EQ(eval.At(2, "actors"), 2);  // both actors evaluated
  EXPECT_GE(eval.At(2, "episodes"), 4);
  // Weight versions reached the actors (they evaluated with the version asked for).
  EXPECT_GE(eval.At(2, "policy_version"), 900);
  // Transitions reached the replay, once each, and the limiter held one learner step per
  // inserted transition: 600 online steps, within the error buffer (16 steps) plus what the two
  // actors still held in their unsent batches (up to 64 rows each) at the end.
  const auto c = ReplayCounters(out + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << Slurp(out + "/logs/replay.log");
  EXPECT_EQ(c.at("rejected"), 0);
  EXPECT_EQ(c.at("duplicates"), 0);
  EXPECT_EQ(c.at("gaps"), 0);
  EXPECT_GE(c.at("limiter_inserts"), 600 - 16 - 2 * 64);
  EXPECT_LE(c.at("limiter_inserts"), 600 + 16 + 2 * 64);
  EXPECT_GE(c.at("limiter_samples"), (600 - 8) * 64);
  // The learner chose its threads from this host's cores and the 2 actors and the replay the
  // launcher started beside it, and said so (the launcher passes its own affinity mask on).
  const dfc::ThreadChoice threads = dfc::ChooseLearnerThreads(
      0, std::getenv("OMP_NUM_THREADS"), dfc::UsableCores(), {.actors = 2, .replay = true});
  EXPECT_NE(Slurp(out + "/logs/learner.log").find("learner: " + threads.reason + "\n"),
            std::string::npos)
      << threads.reason << "\n"
      << Slurp(out + "/logs/learner.log");
}

// Pre-train with `dfc train`, fine-tune with `dfc launch --init-from`: the learner starts at
// the offline run's last step with its networks, so the run is all online.
TEST(LaunchTest, InitFromADfcTrainRunGoesStraightOnline) {
  dfc::testing::ScopedTempDir dir;
  const std::string data = dir.path() + "/data.npz", offline = dir.path() + "/offline";
  const std::string dfc = DFC_BINARY;
  ASSERT_EQ(std::system((dfc +
                         " dataset generate --env pointmaze-tworoute-v0 --episodes 20 "
                         "--out " +
                         data + " > /dev/null 2>&1")
                            .c_str()),
            0);
  ASSERT_EQ(std::system((dfc + " train --agent fql --env pointmaze-tworoute-v0 --dataset " + data +
                         " --set hidden_dims=64,64 --set batch_size=64 --set eval_every=0"
                         " --steps 200 --out " +
                         offline + " > " + dir.path() + "/train.log 2>&1")
                            .c_str()),
            0)
      << Slurp(dir.path() + "/train.log");
  const std::string out = dir.path() + "/run";
  const pid_t pid =
      Launch(Job(out, UniqueDomain(), 1, 200, 150, "--dataset " + data + " --init-from " + offline),
             dir.path() + "/launch.log");
  ASSERT_EQ(WaitExit(pid, 240), 0) << Slurp(dir.path() + "/launch.log");
  const std::string log = Slurp(dir.path() + "/launch.log");
  EXPECT_NE(log.find("; the learner starts from " + offline), std::string::npos) << log;
  EXPECT_NE(log.find("before online fine-tuning: the learner started from " + offline),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("after online fine-tuning  (step 350): success"), std::string::npos) << log;
  EXPECT_NE(Slurp(out + "/logs/learner.log").find(", from " + offline), std::string::npos)
      << Slurp(out + "/logs/learner.log");
  // Every logged step is online and past the checkpoint's 200; the replay fed 150 of them.
  const CsvRows metrics = ReadCsv(out + "/metrics.csv");
  ASSERT_FALSE(metrics.rows.empty());
  EXPECT_GT(metrics.At(0, "step"), 200);
  EXPECT_EQ(metrics.At(0, "online"), 1);
  const auto c = ReplayCounters(out + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << Slurp(out + "/logs/replay.log");
  EXPECT_GE(c.at("limiter_inserts"), 150 - 16 - 64);
  EXPECT_LE(c.at("limiter_inserts"), 150 + 16 + 64);
}

TEST(LaunchTest, AKilledActorIsRestartedAndNothingStalls) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const int domain = UniqueDomain();
  const pid_t pid = Launch(Job(out, domain, 2, 200, 3000), dir.path() + "/launch.log");
  // Once the online phase is under way, SIGKILL actor 0.
  ASSERT_TRUE(
      WaitFor([&] { return Slurp(out + "/metrics.csv").find(",1\n") != std::string::npos; }, 120))
      << Slurp(dir.path() + "/launch.log");
  const pid_t victim = FindProcess(
      {" actor ", "--id 0 ", "--domain " + std::to_string(domain) + " ", "launch-test-"});
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  ASSERT_EQ(WaitExit(pid, 300), 0) << Slurp(dir.path() + "/launch.log");
  const std::string log = Slurp(dir.path() + "/launch.log");
  EXPECT_NE(log.find("actor-0 was killed by signal 9; restarted (incarnation 1"), std::string::npos)
      << log;
  const auto c = ReplayCounters(out + "/logs/replay.log");
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c.at("restarts"), 1);    // the replay saw the new incarnation
  EXPECT_EQ(c.at("duplicates"), 0);  // nothing counted twice
  EXPECT_EQ(c.at("rejected"), 0);
  // The run finished all its steps: nothing stalled on the dead actor. And no evaluation waited
  // for it: the one it was asked for completed with the other actor's episodes (it once stayed
  // pending until the learner's 120 s timeout and was logged after the final one).
  const CsvRows eval = ReadCsv(out + "/eval.csv");
  ASSERT_FALSE(eval.rows.empty());
  EXPECT_EQ(eval.rows.back()[0], 3200);
  for (std::size_t i = 1; i < eval.rows.size(); ++i)
    EXPECT_LT(eval.rows[i - 1][0], eval.rows[i][0]) << Slurp(out + "/eval.csv");
}

TEST(LaunchTest, AKilledReplayRestoresItsSnapshotAndSamplingResumes) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const pid_t pid = Launch(Job(out, UniqueDomain(), 1, 200, 3000, "--snapshot-every 1"),
                           dir.path() + "/launch.log");
  ASSERT_TRUE(
      WaitFor([&] { return Slurp(out + "/metrics.csv").find(",1\n") != std::string::npos; }, 120));
  ASSERT_TRUE(WaitFor([&] { return fs::exists(out + "/replay.dfcsnap"); }, 30));
  const pid_t victim = FindProcess({"replay", "--snapshot", out + "/replay.dfcsnap"});
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  ASSERT_EQ(WaitExit(pid, 300), 0) << Slurp(dir.path() + "/launch.log");
  EXPECT_NE(Slurp(dir.path() + "/launch.log").find("replay was killed by signal 9; restarted"),
            std::string::npos);
  const std::string replay_log = Slurp(out + "/logs/replay.log");
  // Nothing snapshotted is lost: at least the 80,000 offline rows (200 episodes x 400) came back.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(replay_log, m, std::regex("replay: restored (\\d+) rows")))
      << replay_log;
  EXPECT_GE(std::stol(m[1]), 80000);
  // The learner got through all its steps after the restart (no limiter deadlock).
  EXPECT_EQ(ReadCsv(out + "/eval.csv").rows.back()[0], 3200);
}

TEST(LaunchTest, AKilledLearnerResumesFromItsCheckpointWithNewerVersions) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const pid_t pid = Launch(Job(out, UniqueDomain(), 1, 200, 1500, "--learner-threads 1"),
                           dir.path() + "/launch.log");
  ASSERT_TRUE(WaitFor([&] { return fs::exists(out + "/checkpoints/ckpt-0000000400.pb"); }, 120));
  const long before = std::stol(Slurp(out + "/published_version"));
  // The role's own command line ("dfc learner --out RUN ..."), not the launcher's, which holds
  // "--learner-threads" and "--out RUN" too.
  const pid_t victim = FindProcess({" learner --out " + out + " "});
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  ASSERT_EQ(WaitExit(pid, 300), 0) << Slurp(dir.path() + "/launch.log");
  EXPECT_NE(Slurp(dir.path() + "/launch.log").find("learner was killed by signal 9; restarted"),
            std::string::npos);
  const std::string learner_log = Slurp(out + "/logs/learner.log");
  EXPECT_NE(learner_log.find(", resumed"), std::string::npos);
  // --learner-threads wins over the rule, at the start and again on the resume.
  const std::string told = "learner: 1 OpenMP thread (set by threads=1; ";
  const auto first = learner_log.find(told);
  ASSERT_NE(first, std::string::npos) << learner_log;
  EXPECT_NE(learner_log.find(told, first + 1), std::string::npos) << learner_log;
  const long after = std::stol(Slurp(out + "/published_version"));
  EXPECT_GT(after, before);
  EXPECT_GE(after, 1700);
  EXPECT_EQ(ReadCsv(out + "/eval.csv").rows.back()[0], 1700);
}

TEST(LaunchTest, TwoRunsWithDifferentTagsNeverSeeEachOther) {
  dfc::testing::ScopedTempDir dir;
  const int domain = UniqueDomain();  // the same domain for both: only the tags differ
  const std::string a = dir.path() + "/run-a", b = dir.path() + "/run-b";
  const pid_t pa = Launch(Job(a, domain, 2, 200, 400), dir.path() + "/a.log");
  const pid_t pb = Launch(Job(b, domain, 2, 200, 400), dir.path() + "/b.log");
  ASSERT_EQ(WaitExit(pa, 300), 0) << Slurp(dir.path() + "/a.log");
  ASSERT_EQ(WaitExit(pb, 300), 0) << Slurp(dir.path() + "/b.log");
  for (const std::string& run : {a, b}) {
    const CsvRows eval = ReadCsv(run + "/eval.csv");
    ASSERT_FALSE(eval.rows.empty());
    for (std::size_t r = 0; r < eval.rows.size(); ++r) {
      EXPECT_LE(eval.At(r, "actors"), 2) << run;  // never the other run's actors
    }
    const auto c = ReplayCounters(run + "/logs/replay.log");
    ASSERT_FALSE(c.empty());
    EXPECT_EQ(c.at("rejected"), 0);
    EXPECT_EQ(c.at("restarts"), 0);
    EXPECT_LE(c.at("limiter_inserts"), 400 + 16 + 2 * 64);  // only its own actors' data
  }
}

}  // namespace
