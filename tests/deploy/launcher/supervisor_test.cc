// Tests deploy/launcher/supervisor.{h,cc} with /bin/sh as the program: children's logs, the
// restart policy (restart arguments, incarnations, the restart budget), the essential child, and
// Stop reaching a child that ignores nothing.
#include "deploy/launcher/supervisor.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace dfc::deploy {
namespace {

// Polls until `done` or 10 s.
template <typename Done>
void PollUntil(Supervisor& sup, Done done) {
  for (int i = 0; i < 1000 && !done(); ++i) {
    sup.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(SupervisorTest, AnEssentialChildThatExitsZeroEndsTheRunAndLogsToItsFile) {
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  ASSERT_TRUE(
      sup.Start(
             {.name = "learner", .args = {"-c", "echo hello from the learner"}, .essential = true})
          .ok());
  PollUntil(sup, [&] { return sup.essential_done(); });
  EXPECT_TRUE(sup.essential_done());
  EXPECT_FALSE(sup.essential_failed());
  EXPECT_EQ(testing::ReadWholeFile(dir.path() + "/learner.log"), "hello from the learner\n");
}

TEST(SupervisorTest, AFailingChildIsRestartedWithItsRestartArgsAndIncarnationUntilItsBudget) {
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  // sh -c SCRIPT NAME ARGS...: $0 is NAME, "$@" what the supervisor appends.
  ASSERT_TRUE(sup.Start({.name = "actor-0",
                         .args = {"-c", "echo \"$@\"; exit 3", "sh"},
                         .restart_args = {"--resume"},
                         .pass_incarnation = true,
                         .max_restarts = 2,
                         .essential = true})
                  .ok());
  PollUntil(sup, [&] { return sup.children()[0].finished; });
  const ChildState& c = sup.children()[0];
  EXPECT_TRUE(c.finished);
  EXPECT_EQ(c.restarts, 2);
  EXPECT_EQ(c.incarnation, 2u);
  EXPECT_EQ(c.last_exit, 3);
  EXPECT_TRUE(sup.essential_failed());
  EXPECT_EQ(testing::ReadWholeFile(dir.path() + "/actor-0.log"),
            "--incarnation 0\n--resume --incarnation 1\n--resume --incarnation 2\n");
}

TEST(SupervisorTest, StopEndsRunningChildrenWithoutRestartingThem) {
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  ASSERT_TRUE(sup.Start({.name = "replay", .args = {"-c", "sleep 30"}}).ok());
  ASSERT_TRUE(sup.children()[0].running);
  const auto start = std::chrono::steady_clock::now();
  sup.Stop(5.0);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  const ChildState& c = sup.children()[0];
  EXPECT_FALSE(c.running);
  EXPECT_EQ(c.restarts, 0);
  EXPECT_EQ(c.last_exit, 128 + 15);  // SIGTERM
}

// Issue 28: an actor that exits alike at every start (a config without a free participant index
// for it) is given up after max_same_failures, with its last log line, and never restarted again.
TEST(SupervisorTest, AChildFailingTheSameWayKTimesInARowIsMarkedFailedWithItsLastLine) {
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  ASSERT_TRUE(sup.Start({.name = "actor-31",
                         .args = {"-c", "echo starting; echo 'no free participant index'; exit 4"},
                         .pass_incarnation = false,
                         .max_restarts = 20,
                         .max_same_failures = 3})
                  .ok());
  std::vector<std::string> report;
  for (int i = 0; i < 1000 && !sup.children()[0].finished; ++i) {
    for (auto& line : sup.Poll()) report.push_back(line);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const ChildState& c = sup.children()[0];
  EXPECT_TRUE(c.failed);
  EXPECT_TRUE(c.finished);
  EXPECT_EQ(c.restarts, 2);  // started 3 times
  EXPECT_EQ(c.same_failures, 3);
  EXPECT_EQ(c.last_exit, 4);
  EXPECT_EQ(c.last_error, "no free participant index");
  EXPECT_EQ(c.last_error_before, "starting");
  ASSERT_FALSE(report.empty());
  EXPECT_EQ(report.back().rfind("actor-31 failed 3 times in a row (exited with code 4): no free "
                                "participant index [before it: starting]; not restarted",
                                0),
            0u)
      << report.back();
  // Not restarted again, however long it is polled.
  for (int i = 0; i < 50; ++i) {
    EXPECT_TRUE(sup.Poll().empty());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(testing::ReadWholeFile(dir.path() + "/actor-31.log"),
            "starting\nno free participant index\nstarting\nno free participant index\n"
            "starting\nno free participant index\n");
}

TEST(SupervisorTest, AnEssentialChildFailingAlikeEndsTheRunAsFailed) {
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  ASSERT_TRUE(sup.Start({.name = "learner",
                         .args = {"-c", "echo 'bad config'; exit 2"},
                         .max_restarts = 5,
                         .essential = true,
                         .max_same_failures = 2})
                  .ok());
  PollUntil(sup, [&] { return sup.essential_failed(); });
  EXPECT_TRUE(sup.essential_failed());
  EXPECT_EQ(sup.children()[0].restarts, 1);
}

// Different last lines, or a good run in between, are not "the same failure in a row".
TEST(SupervisorTest, DifferentFailuresOrAGoodRunInBetweenDoNotCountAsTheSame) {
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  // Its line names the incarnation: a different line each time.
  ASSERT_TRUE(sup.Start({.name = "actor-0",
                         .args = {"-c", "echo \"$@\"; exit 3", "sh"},
                         .pass_incarnation = true,
                         .max_restarts = 3,
                         .max_same_failures = 2})
                  .ok());
  // The same line each time, but each run lasts past ran_well_s.
  ASSERT_TRUE(sup.Start({.name = "actor-1",
                         .args = {"-c", "sleep 0.3; echo same; exit 3"},
                         .max_restarts = 3,
                         .max_same_failures = 2,
                         .ran_well_s = 0.2})
                  .ok());
  for (int i = 0; i < 1000 && !(sup.children()[0].finished && sup.children()[1].finished); ++i) {
    sup.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (const ChildState& c : sup.children()) {
    EXPECT_TRUE(c.finished) << c.spec.name;
    EXPECT_FALSE(c.failed) << c.spec.name;
    EXPECT_EQ(c.restarts, 3) << c.spec.name << ": ran out of its restart budget instead";
    EXPECT_EQ(c.same_failures, 1) << c.spec.name;
  }
}

// A crash loop waits between restarts: 0, 0.25, 0.5, ... up to 8 s.
TEST(SupervisorTest, RestartsAfterQuickFailuresBackOff) {
  EXPECT_EQ(Supervisor::BackoffSeconds(1), 0.0);
  EXPECT_EQ(Supervisor::BackoffSeconds(2), 0.25);
  EXPECT_EQ(Supervisor::BackoffSeconds(3), 0.5);
  EXPECT_EQ(Supervisor::BackoffSeconds(6), 4.0);
  EXPECT_EQ(Supervisor::BackoffSeconds(7), 8.0);
  EXPECT_EQ(Supervisor::BackoffSeconds(100), 8.0);
  // Measured on a real child: four quick failures take at least 0 + 0.25 + 0.5 s of waiting.
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(sup.Start({.name = "a",
                         .args = {"-c", "echo \"$@\"; exit 1", "sh"},
                         .pass_incarnation = true,
                         .max_restarts = 3})
                  .ok());
  PollUntil(sup, [&] { return sup.children()[0].finished; });
  EXPECT_EQ(sup.children()[0].restarts, 3);
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(750));
}

TEST(SupervisorTest, AChildThatCannotStartIsReported) {
  Supervisor sup("/bin/sh", "/nonexistent/dir/for/logs");
  const Status s = sup.Start({.name = "x", .args = {"-c", "true"}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("cannot open /nonexistent/dir/for/logs/x.log"), std::string::npos)
      << s.message();
}

}  // namespace
}  // namespace dfc::deploy

namespace dfc::deploy {
namespace {

TEST(SupervisorTest, TheLauncherStatusCountsItsChildren) {
  testing::ScopedTempDir dir;
  Supervisor sup("/bin/sh", dir.path());
  ASSERT_TRUE(sup.Start({.name = "replay", .args = {"-c", "sleep 30"}}).ok());
  ASSERT_TRUE(sup.Start({.name = "actor-0", .args = {"-c", "exit 2"}, .max_restarts = 1}).ok());
  PollUntil(sup, [&] { return sup.children()[1].finished; });
  const transport::ProcessStatus s = LauncherStatus(sup, "running", "h", 42, 3.5);
  EXPECT_EQ(s.role, "launcher");
  EXPECT_EQ(s.state, "running");
  EXPECT_EQ(s.pid, 42);
  auto metric = [&](const char* name) {
    for (const auto& [k, v] : s.metrics) {
      if (k == name) return v;
    }
    return -1.0;
  };
  EXPECT_EQ(metric("children"), 2);
  EXPECT_EQ(metric("running"), 1);
  EXPECT_EQ(metric("restarts"), 1);
  EXPECT_EQ(metric("failed"), 1);
  // The actors as the launcher reports them ("actors 28/40 collecting").
  const transport::ProcessStatus t = LauncherStatus(
      sup, "running", "h", 42, 3.5, {.planned = 40, .joined = 28, .collecting = 27, .failed = 12});
  auto tally = [&](const char* name) {
    for (const auto& [k, v] : t.metrics) {
      if (k == name) return v;
    }
    return -1.0;
  };
  EXPECT_EQ(tally("actors_planned"), 40);
  EXPECT_EQ(tally("actors_joined"), 28);
  EXPECT_EQ(tally("actors_collecting"), 27);
  EXPECT_EQ(tally("actors_failed"), 12);
  sup.Stop(5.0);
}

}  // namespace
}  // namespace dfc::deploy
