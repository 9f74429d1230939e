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
  sup.Stop(5.0);
}

}  // namespace
}  // namespace dfc::deploy
