// `dfc launch` at the edges of what one host holds (issue 28, "Scaling the actor count"): a plan
// over the per-host participant limit is refused before anything starts, and an actor that fails
// the same way at every start (here the real failure of the issue's report: a Cyclone config with
// too few participant indices, so the last actors find no free one) is given up with its error
// line; the launch then exits non-zero naming it, or with --allow-fewer-actors finishes and says
// how many ran. Real processes, real Cyclone DDS on loopback; fast (seconds each).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "tests/integration/launch_process.h"
#include "tests/integration/run_files.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using dfc::testing::Job;
using dfc::testing::Launch;
using dfc::testing::Slurp;
using dfc::testing::UniqueDomain;
using dfc::testing::WaitExit;

// The shipped loopback config (deploy/cyclonedds-local.xml), as a user would copy it, with its
// participant cap lowered to `cap` indices (Cyclone offers 0 .. MaxAutoParticipantIndex - 1).
std::string CappedConfig(const std::string& dir, int cap) {
  std::string xml = Slurp(std::string(DFC_SOURCE_DIR) + "/deploy/cyclonedds-local.xml");
  const std::regex max(R"(<MaxAutoParticipantIndex>\d+</MaxAutoParticipantIndex>)");
  EXPECT_TRUE(std::regex_search(xml, max)) << "deploy/cyclonedds-local.xml lost its cap";
  xml = std::regex_replace(
      xml, max, "<MaxAutoParticipantIndex>" + std::to_string(cap) + "</MaxAutoParticipantIndex>");
  const std::string path = dir + "/cyclonedds-capped.xml";
  std::ofstream(path) << xml;
  return "file://" + path;
}

TEST(LaunchLimitsTest, APlanOverThePerHostLimitIsRefusedBeforeAnythingStarts) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const std::string log = dir.path() + "/launch.log";
  // 116 actors + replay + learner + launcher + 2 spare = 121 > 120.
  const pid_t pid = Launch(Job(out, UniqueDomain(), 116, 100, 100), log);
  EXPECT_EQ(WaitExit(pid, 60), 2) << Slurp(log);
  const std::string text = Slurp(log);
  for (const char* part : {"121 DDS participants", "at most 120", "at most 115 actors",
                           "--roles actors", "--actor-id-base"}) {
    EXPECT_NE(text.find(part), std::string::npos) << part << " not in:\n" << text;
  }
  EXPECT_FALSE(fs::exists(out)) << "the refused launch created its run directory";
}

TEST(LaunchLimitsTest, AnActorFailingAlikeAtEveryStartStopsTheLaunchNamingItAndItsError) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const std::string log = dir.path() + "/launch.log";
  // An actors-only host with 3 actors under a config of 3 indices: the launcher and two actors
  // take them, the third finds none, five times in a row.
  const std::string config = CappedConfig(dir.path(), 3);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid =
      Launch(Job(out, UniqueDomain(), 3, 100, 100, "--roles actors --dds-config " + config), log);
  const int code = WaitExit(pid, 120);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string text = Slurp(log);
  EXPECT_EQ(code, 1) << text;
  EXPECT_LT(seconds, 60) << text;
  // Warned before starting, then named in the end.
  EXPECT_NE(text.find("--dds-config lets 3 DDS participants start on this host"), std::string::npos)
      << text;
  const std::regex failed(R"(actor-[0-2] failed 5 times in a row[^\n]*free participant index)");
  EXPECT_TRUE(std::regex_search(text, failed)) << text;
  EXPECT_NE(text.find("1 of 3 actors failed for good"), std::string::npos) << text;
  EXPECT_NE(text.find("--allow-fewer-actors"), std::string::npos) << text;
  // Restarted 4 times, then never again: 5 starts in its log, not hundreds.
  int most_starts = 0;
  for (int id = 0; id < 3; ++id) {
    const std::string actor_log = Slurp(out + "/logs/actor-" + std::to_string(id) + ".log");
    int starts = 0;
    for (std::size_t at = 0;
         (at = actor_log.find("free participant index", at)) != std::string::npos; ++at) {
      ++starts;
    }
    most_starts = std::max(most_starts, starts);
  }
  EXPECT_GE(most_starts, 5);
  EXPECT_LE(most_starts, 10);  // Cyclone may say it twice per start (its own line and dfc's)
}

TEST(LaunchLimitsTest, WithAllowFewerActorsTheRunFinishesAndSaysHowManyRan) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const std::string log = dir.path() + "/launch.log";
  // 5 indices: the launcher, the replay and the learner (started first), two actors; the third
  // actor fails at every start.
  const std::string config = CappedConfig(dir.path(), 5);
  // Long enough (200 + 400 steps) for the third actor's five failures and backoffs (about 3 s).
  const pid_t pid = Launch(
      Job(out, UniqueDomain(), 3, 200, 400, "--allow-fewer-actors --dds-config " + config), log);
  const int code = WaitExit(pid, 240);
  const std::string text = Slurp(log);
  ASSERT_EQ(code, 0) << text;
  const std::regex failed(R"(actor-[0-2] failed 5 times in a row[^\n]*free participant index)");
  EXPECT_TRUE(std::regex_search(text, failed)) << text;
  EXPECT_NE(text.find("2 of 3 actors ran (--allow-fewer-actors)"), std::string::npos) << text;
  EXPECT_NE(text.find("run done"), std::string::npos) << text;
}

}  // namespace
