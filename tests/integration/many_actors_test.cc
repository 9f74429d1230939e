// 64 actors on one host (issue 28): a short FQL run at cpu-small through `dfc launch --actors 64`,
// real processes over Cyclone DDS on loopback. Every actor must join (its status seen) and insert
// (batches sent, accepted by the replay: nothing rejected, duplicated or missing), and the
// launcher must say "actors 64/64" in its progress line and in its own status row. Online the
// actors spend most of their time throttled by the replay's rate limiter. It also prints what an
// actor costs here (RSS, threads) and the learner's steps/s, which on 2 cores measures CPU
// contention with 64 processes, not DDS. Labelled slow; every process it starts is stopped.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/launch_process.h"
#include "tests/integration/run_files.h"
#include "tests/integration/status_watch.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::testing::ReplayCounters;
using dfc::testing::Slurp;

// VmRSS (KiB) and Threads of a live process from /proc; {-1, -1} when gone.
std::pair<long, long> RssAndThreads(int pid) {
  std::istringstream in(Slurp("/proc/" + std::to_string(pid) + "/status"));
  long rss = -1, threads = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) rss = std::stol(line.substr(6));
    if (line.rfind("Threads:", 0) == 0) threads = std::stol(line.substr(8));
  }
  return {rss, threads};
}

// Whether `pid` still runs a dfc of this test's run (its command line names the tag).
bool OursAlive(int pid, const std::string& tag) {
  const std::string cmdline = Slurp("/proc/" + std::to_string(pid) + "/cmdline");
  return cmdline.find(tag) != std::string::npos;
}

TEST(ManyActorsTest, SixtyFourActorsOnOneHostAllJoinAndInsertAndTheLauncherSays64Of64) {
  constexpr int kActors = 64;
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run", log = dir.path() + "/launch.log";
  const int domain = dfc::testing::UniqueDomain();
  const std::string tag = dfc::testing::UniqueTag();
  // The launch sizes its config to replay + learner + 64 actors + launcher + 2 spare = 69; this
  // watch takes one of the spare indices, as a `dfc monitor` would.
  dfc::testing::StatusWatch watch(tag, domain, 69);
  ASSERT_EQ(watch.error(), "");
  std::ostringstream args;
  // cpu-small with a small learner network: 64 processes take most of the 2 cores, so the
  // learner gets little of them (1 step/s at cpu-small's 256-wide nets in a CI run, 560 s in
  // all); 64-wide nets make each of its steps cheap enough for a short run.
  args << "--env pointmaze-tworoute-v0 --agent fql --preset cpu-small --set hidden_dims=64,64"
       << " --set batch_size=64 --set eval_every=200"
       << " --set eval_episodes=2 --set checkpoint_every=1000 --actors " << kActors
       << " --offline-steps 200 --online-steps 3000 --domain " << domain << " --out " << out;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = dfc::testing::Launch(args.str(), log, tag);

  // While it runs: the actors' pids from their statuses, and once all have joined, what each
  // costs (RSS, threads).
  std::set<int> actor_pids;
  std::vector<long> rss_kib, threads;
  int code = -1;
  // The offline phase (200 steps) gives the 64 processes time to start and discover each other
  // (about 90 s on 2 cores under other engineers' load); online, each actor gets its share of
  // every insert budget, so all of them insert.
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(540)) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    for (const auto& [key, s] : watch.Latest()) {
      if (s.role == "actor" && s.pid > 0) actor_pids.insert(s.pid);
    }
    if (rss_kib.empty() && static_cast<int>(actor_pids.size()) == kActors &&
        watch.Max("learner/0", "online") > 0.5) {
      for (int p : actor_pids) {
        const auto [r, t] = RssAndThreads(p);
        if (r > 0) rss_kib.push_back(r), threads.push_back(t);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (code < 0) code = dfc::testing::WaitExit(pid, 0);  // ran too long: stopped like Ctrl-C
  // Nothing of the run may outlive the test, whatever happened to its launcher.
  for (int p : actor_pids) {
    if (OursAlive(p, tag)) kill(p, SIGKILL);
  }
  const std::string text = Slurp(log);
  ASSERT_EQ(code, 0) << (code < 0 ? "ran past 540 s\n" : "") << text;

  // Every actor joined and sent, and the launcher counted them.
  EXPECT_TRUE(std::regex_search(text, std::regex("actors 64/64"))) << text;
  EXPECT_EQ(watch.Max("launcher/0", "actors_joined"), kActors);
  EXPECT_EQ(watch.Max("launcher/0", "actors_planned"), kActors);
  EXPECT_EQ(watch.Max("launcher/0", "actors_failed"), 0);
  int sent = 0;
  for (int id = 0; id < kActors; ++id) {
    const double batches = watch.Max("actor/" + std::to_string(id), "batches_sent");
    EXPECT_GE(batches, 1) << "actor " << id << " sent nothing";
    sent += batches >= 1;
  }
  // What the replay accepted: every batch valid, once each, none missing.
  const auto c = ReplayCounters(out + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << Slurp(out + "/logs/replay.log");
  EXPECT_GE(c.at("transitions_inserted"), kActors);
  EXPECT_EQ(c.at("rejected"), 0);
  // A duplicate is a batch sent again that the replay already held: every one is an actor's
  // re-send (the first ack an actor sees re-sends what it kept), never a batch sent twice as new.
  double resent = 0;
  for (int id = 0; id < kActors; ++id) resent += watch.Max("actor/" + std::to_string(id), "resent");
  EXPECT_LE(c.at("duplicates"), resent);
  EXPECT_EQ(c.at("gaps"), 0);
  // The limiter held: 3000 online steps admit 3000 transitions plus its slack (16 learner steps),
  // and each actor may overshoot by at most one batch (64 rows); twice that bound for margin.
  // An actor that collected before it heard the replay once put 50,000 rows in here.
  EXPECT_LE(c.at("transitions_inserted"), 2 * (3000 + 16 + kActors * 64));
  EXPECT_EQ(text.find("failed"), std::string::npos) << text;

  std::sort(rss_kib.begin(), rss_kib.end());
  std::sort(threads.begin(), threads.end());
  std::string steps_line;
  const std::regex progress(R"(learner \d+/\d+ \(online, \d+ steps/s\))");
  for (std::sregex_iterator it(text.begin(), text.end(), progress), end; it != end; ++it) {
    steps_line = it->str();
  }
  std::printf(
      "64 actors: %.1f s; %d of 64 sent; replay: %lld transitions inserted; the replay's "
      "status saw up to %.0f actors active at once; last progress: %s\n",
      seconds, sent, c.at("transitions_inserted"), watch.Max("replay/0", "actors"),
      steps_line.c_str());
  if (!rss_kib.empty()) {
    std::printf(
        "an actor online (%zu sampled): RSS median %.1f MB (%.1f .. %.1f), threads median %ld (%ld "
        ".. %ld)\n",
        rss_kib.size(), rss_kib[rss_kib.size() / 2] / 1024.0, rss_kib.front() / 1024.0,
        rss_kib.back() / 1024.0, threads[threads.size() / 2], threads.front(), threads.back());
  }
}

}  // namespace
