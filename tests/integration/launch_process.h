// Starting `dfc launch` as a user does, for the multi-process tests: a domain and a tag of each
// test's own, the launch in the background with its output in a file, its exit awaited with a
// deadline (then stopped as Ctrl-C would), and the small fast job they all run.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace dfc::testing {

// A domain id of its own per test (DDS ports are per domain), from the pid and a counter.
inline int UniqueDomain() {
  static int counter = 0;
  return 20 + (static_cast<int>(getpid()) * 7 + counter++ * 13) % 200;
}

// A discovery tag of its own per launch, so no two runs of these tests ever meet.
inline std::string UniqueTag() {
  static int counter = 0;
  return "launch-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

// `argv` (argv[0] a path) in the background, stdout and stderr into `log`; its pid.
inline pid_t SpawnLogged(std::vector<std::string> argv_s, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::FILE* out = std::freopen(log.c_str(), "w", stdout);
    (void)out;
    dup2(fileno(stdout), fileno(stderr));
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// `dfc launch ARGS` (space-separated, no quoting) in the background, its output in `log`. The
// pid is the launcher's own, so a SIGTERM to it stops the whole run.
inline pid_t Launch(const std::string& args, const std::string& log,
                    const std::string& tag = UniqueTag()) {
  std::vector<std::string> argv_s = {DFC_BINARY, "launch", "--tag", tag};
  std::istringstream in(args);
  for (std::string a; in >> a;) argv_s.push_back(a);
  return SpawnLogged(std::move(argv_s), log);
}

// The exit code, or -1 after `seconds` (the launch is then killed).
inline int WaitExit(pid_t pid, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGTERM);  // the launcher stops its children, then exits
  std::this_thread::sleep_for(std::chrono::seconds(20));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return -1;
}

// A small, fast job: FQL, [64, 64], batch 64, on the two-route maze.
inline std::string Job(const std::string& out, int domain, int actors, long offline, long online,
                       const std::string& extra = "") {
  std::ostringstream s;
  s << "--env pointmaze-tworoute-v0 --agent fql --set hidden_dims=64,64 --set batch_size=64"
    << " --set eval_every=" << offline << " --set eval_episodes=4 --set checkpoint_every=200"
    << " --actors " << actors << " --offline-steps " << offline << " --online-steps " << online
    << " --domain " << domain << " --out " << out << " " << extra;
  return s.str();
}

// The pid of a live process whose command line contains all of `needles`, or -1 (a role process
// a test kills).
inline pid_t FindProcess(const std::vector<std::string>& needles) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path().string() + "/cmdline");
    std::stringstream text;
    text << in.rdbuf();
    std::string cmdline = text.str();
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    bool all = !cmdline.empty();
    for (const auto& n : needles) all = all && cmdline.find(n) != std::string::npos;
    if (all) return static_cast<pid_t>(std::stoi(name));
  }
  return -1;
}

// Waits until `pred` holds or `seconds` pass, checking every `poll`; returns pred() at the end.
inline bool WaitFor(const std::function<bool()>& pred, double seconds,
                    std::chrono::milliseconds poll = std::chrono::milliseconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(poll);
  }
  return pred();
}

}  // namespace dfc::testing
