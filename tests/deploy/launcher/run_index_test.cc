// Tests deploy/launcher/run_index.{h,cc}: the index's place under XDG_STATE_HOME (or ~/.local/
// state), whole-line appends that survive concurrent writers (4 processes x 50 appends at once
// give 200 parseable lines), unreadable lines skipped, and the newest-per-directory listing.
#include "deploy/launcher/run_index.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <string>

#include "tests/support/temp_dir.h"

namespace dfc::deploy {
namespace {

// Sets an environment variable for one scope, restoring it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    if (value != nullptr) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

TEST(RunIndexTest, LivesUnderXdgStateHomeElseHomesLocalState) {
  {
    ScopedEnv state("XDG_STATE_HOME", "/tmp/xdg-state");
    EXPECT_EQ(RunIndexPath(), "/tmp/xdg-state/dfc/runs.jsonl");
  }
  ScopedEnv home("HOME", "/home/u");
  {
    ScopedEnv state("XDG_STATE_HOME", nullptr);
    EXPECT_EQ(RunIndexPath(), "/home/u/.local/state/dfc/runs.jsonl");
  }
  {
    ScopedEnv state("XDG_STATE_HOME", "relative/dir");  // invalid under XDG: ignored
    EXPECT_EQ(RunIndexPath(), "/home/u/.local/state/dfc/runs.jsonl");
  }
}

TEST(RunIndexTest, AppendsReadBackAndBadLinesAreSkipped) {
  dfc::testing::ScopedTempDir dir;
  const std::string path = dir.File("state/dfc/runs.jsonl");
  ASSERT_TRUE(AppendRunRecord(path, {.dir = "/r/1",
                                     .domain = 4,
                                     .tag = "dfc-1",
                                     .env = "e1",
                                     .host = "h",
                                     .pid = 11,
                                     .started_unix_s = 100})
                  .ok());
  std::ofstream(path, std::ios::app) << "{\"dir\": \"/r/torn\", \"dom\n";  // a torn line
  ASSERT_TRUE(AppendRunRecord(path, {.dir = "/r/2", .domain = 0, .tag = "", .host = "h"}).ok());
  StatusOr<std::vector<RunRecord>> read = ReadRunIndex(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  ASSERT_EQ(read->size(), 2u);
  EXPECT_EQ((*read)[0].dir, "/r/1");
  EXPECT_EQ((*read)[0].domain, 4);
  EXPECT_EQ((*read)[0].tag, "dfc-1");
  EXPECT_EQ((*read)[0].env, "e1");
  EXPECT_EQ((*read)[0].host, "h");
  EXPECT_EQ((*read)[0].pid, 11);
  EXPECT_EQ((*read)[0].started_unix_s, 100);
  EXPECT_EQ((*read)[1].dir, "/r/2");
  EXPECT_TRUE(ReadRunIndex(dir.File("none.jsonl"))->empty());  // no file: no runs, no error
  EXPECT_FALSE(AppendRunRecord("", {}).ok());
}

TEST(RunIndexTest, ConcurrentAppendsFromSeveralProcessesKeepEveryLineWhole) {
  dfc::testing::ScopedTempDir dir;
  const std::string path = dir.File("runs.jsonl");
  constexpr int kWriters = 4, kEach = 50;
  // A long directory name makes each line ~2 KB, so torn or interleaved writes would show.
  const std::string long_dir(2000, 'd');
  std::vector<pid_t> children;
  for (int w = 0; w < kWriters; ++w) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      for (int i = 0; i < kEach; ++i) {
        const Status s = AppendRunRecord(
            path,
            {.dir = "/" + long_dir + std::to_string(w * kEach + i), .domain = w, .host = "h"});
        if (!s.ok()) _exit(1);
      }
      _exit(0);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  StatusOr<std::vector<RunRecord>> read = ReadRunIndex(path);
  ASSERT_TRUE(read.ok());
  ASSERT_EQ(read->size(), static_cast<std::size_t>(kWriters * kEach));
  std::set<std::string> dirs;
  for (const RunRecord& r : *read) dirs.insert(r.dir);
  EXPECT_EQ(dirs.size(), static_cast<std::size_t>(kWriters * kEach));
}

TEST(RunIndexTest, RecentRunsAreTheNewestPerDirectoryOnThisHost) {
  const std::vector<RunRecord> records = {{.dir = "/a", .domain = 1, .host = "h"},
                                          {.dir = "/b", .domain = 2, .host = "h"},
                                          {.dir = "/c", .domain = 3, .host = "other"},
                                          {.dir = "/a", .domain = 4, .host = "h"},
                                          {.dir = "/d", .domain = 5, .host = "h"}};
  const std::vector<RunRecord> recent = RecentRunsOn(records, "h", 10);
  ASSERT_EQ(recent.size(), 3u);
  EXPECT_EQ(recent[0].dir, "/d");
  EXPECT_EQ(recent[1].dir, "/a");
  EXPECT_EQ(recent[1].domain, 4);  // the relaunch, not the first launch
  EXPECT_EQ(recent[2].dir, "/b");
  EXPECT_EQ(RecentRunsOn(records, "h", 2).size(), 2u);
}

}  // namespace
}  // namespace dfc::deploy
