#include "deploy/launcher/supervisor.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <regex>
#include <thread>

namespace dfc::deploy {
namespace {

// The last `n` non-empty lines `path` got from offset `from` on (what one incarnation wrote; its
// last 4 KiB are enough), oldest first; empty when unreadable.
std::vector<std::string> LastLogLines(const std::string& path, std::streamoff from, int n) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return {};
  const std::streamoff size = in.tellg();
  from = std::max(from, size - 4096);
  if (from < 0 || from >= size) return {};
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  std::vector<std::string> lines;
  std::size_t end = tail.size();
  while (static_cast<int>(lines.size()) < n && end > 0) {
    const std::size_t last = tail.find_last_not_of("\r\n \t", end - 1);
    if (last == std::string::npos) break;
    const std::size_t begin = tail.find_last_of('\n', last);
    const std::size_t start = begin == std::string::npos ? 0 : begin + 1;
    lines.insert(lines.begin(), tail.substr(start, last + 1 - start));
    end = start;
  }
  return lines;
}

// A Cyclone log line without its "<seconds>.<micros> [<thread>]   " prefix, which differs at
// every start; other lines as they are.
std::string WithoutCycloneStamp(const std::string& line) {
  static const std::regex kStamp(R"(^\d+\.\d+ \[\d+\]\s+)");
  return std::regex_replace(line, kStamp, "");
}
}  // namespace

double Supervisor::BackoffSeconds(int quick_failures) {
  if (quick_failures <= 1) return 0.0;
  double d = 0.25;
  for (int i = 2; i < quick_failures && d < 8.0; ++i) d *= 2;
  return d < 8.0 ? d : 8.0;
}

Supervisor::Supervisor(std::string program, std::string log_dir)
    : program_(std::move(program)), log_dir_(std::move(log_dir)) {}

Supervisor::~Supervisor() {
  if (!stopping_) Stop(5.0);
}

Status Supervisor::Start(const ChildSpec& spec) {
  ChildState c;
  c.spec = spec;
  DFC_RETURN_IF_ERROR(Spawn(c, false));
  children_.push_back(std::move(c));
  return Status::Ok();
}

Status Supervisor::Spawn(ChildState& c, bool restart) {
  std::vector<std::string> args = {program_};
  args.insert(args.end(), c.spec.args.begin(), c.spec.args.end());
  if (restart) args.insert(args.end(), c.spec.restart_args.begin(), c.spec.restart_args.end());
  if (c.spec.pass_incarnation) {
    args.push_back("--incarnation");
    args.push_back(std::to_string(c.incarnation));
  }
  const std::string log = log_dir_ + "/" + c.spec.name + ".log";
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return Status::Error("cannot open " + log + ": " + std::strerror(errno));
  c.log_offset = ::lseek(fd, 0, SEEK_END);  // where this incarnation's lines begin
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    return Status::Error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: logs, a process group of its own (a Ctrl-C reaches the launcher, which stops the
    // children in order), the passive OpenMP wait policy, then the role.
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    // Nothing else of the launcher's: its DDS sockets (Cyclone opens them without CLOEXEC) would
    // stay bound in every child, holding the launcher's participant ports for as long as they run.
    ::close_range(3, ~0U, 0);
    ::setpgid(0, 0);
    ::setenv("OMP_WAIT_POLICY", "passive", 0);
    ::execv(program_.c_str(), argv.data());
    std::fprintf(stderr, "exec %s: %s\n", program_.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fd);
  c.pid = pid;
  c.running = true;
  c.started = std::chrono::steady_clock::now();
  return Status::Ok();
}

std::vector<std::string> Supervisor::Poll() {
  std::vector<std::string> report;
  const auto now = std::chrono::steady_clock::now();
  for (ChildState& c : children_) {
    if (c.restart_pending && !stopping_ && now >= c.restart_at) {
      c.restart_pending = false;
      const Status s = Spawn(c, true);
      if (!s.ok()) {
        c.finished = true;
        report.push_back(c.spec.name + " restart failed: " + s.message());
      }
      continue;
    }
    if (!c.running) continue;
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r != c.pid) continue;
    c.running = false;
    c.last_exit = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const std::string how = WIFEXITED(status)
                                ? "exited with code " + std::to_string(WEXITSTATUS(status))
                                : "was killed by signal " + std::to_string(WTERMSIG(status));
    if (stopping_ || (WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      c.finished = true;
      if (!stopping_) report.push_back(c.spec.name + " finished");
      continue;
    }
    // The same failure again (exit code and last log line), without a good run in between?
    // Its last line is the signature (dfc's own error line); the line before it, when this
    // incarnation wrote one, often says why (Cyclone prints its reason there).
    const std::vector<std::string> lines =
        LastLogLines(log_dir_ + "/" + c.spec.name + ".log", c.log_offset, 2);
    const std::string line = lines.empty() ? "" : lines.back();
    c.last_error_before = lines.size() == 2 ? WithoutCycloneStamp(lines.front()) : "";
    const bool ran_well =
        std::chrono::duration<double>(now - c.started).count() >= c.spec.ran_well_s;
    const bool same = c.same_failures > 0 && line == c.last_error && c.last_exit == c.failed_exit;
    if (ran_well) c.quick_failures = 0;
    c.same_failures = same && !ran_well ? c.same_failures + 1 : 1;
    ++c.quick_failures;
    c.last_error = line;
    c.failed_exit = c.last_exit;
    if (c.spec.max_same_failures > 0 && c.same_failures >= c.spec.max_same_failures) {
      c.finished = true;
      c.failed = true;
      report.push_back(
          c.spec.name + " failed " + std::to_string(c.same_failures) + " times in a row (" + how +
          "): " + (line.empty() ? "(empty log)" : line) +
          (c.last_error_before.empty() ? "" : " [before it: " + c.last_error_before + "]") +
          "; not restarted (log " + log_dir_ + "/" + c.spec.name + ".log)");
      continue;
    }
    if (c.restarts >= c.spec.max_restarts) {
      c.finished = true;
      report.push_back(c.spec.name + " " + how + "; out of restarts (" +
                       std::to_string(c.spec.max_restarts) + "), not restarted");
      continue;
    }
    ++c.restarts;
    ++c.incarnation;
    // A crash loop waits between restarts (its log says why it fails; restarting at once
    // would only repeat it, 252 times in 30 s in issue 28's report).
    const double delay = BackoffSeconds(c.quick_failures);
    if (delay > 0) {
      c.restart_pending = true;
      c.restart_at = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(delay));
      char when[32];
      std::snprintf(when, sizeof(when), "%.2g s", delay);
      report.push_back(c.spec.name + " " + how + "; restarting in " + when + " (incarnation " +
                       std::to_string(c.incarnation) + ", log " + log_dir_ + "/" + c.spec.name +
                       ".log)");
      continue;
    }
    const Status s = Spawn(c, true);
    report.push_back(c.spec.name + " " + how + "; " +
                     (s.ok() ? "restarted (incarnation " + std::to_string(c.incarnation) +
                                   ", log " + log_dir_ + "/" + c.spec.name + ".log)"
                             : "restart failed: " + s.message()));
  }
  return report;
}

void Supervisor::Stop(double grace_s) {
  stopping_ = true;
  for (ChildState& c : children_) {
    if (c.running) ::kill(c.pid, SIGTERM);
    if (c.restart_pending) c.restart_pending = false, c.finished = true;  // never restarted now
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  for (;;) {
    Poll();
    bool any = false;
    for (const ChildState& c : children_) any = any || c.running;
    if (!any) return;
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (ChildState& c : children_) {
    if (!c.running) continue;
    ::kill(c.pid, SIGKILL);
    int status = 0;
    ::waitpid(c.pid, &status, 0);
    c.running = false;
    c.finished = true;
  }
}

transport::ProcessStatus LauncherStatus(const Supervisor& sup, const std::string& state,
                                        const std::string& host, int pid, double time_s,
                                        const ActorTally& actors) {
  transport::ProcessStatus s;
  s.role = "launcher";
  s.host = host;
  s.pid = pid;
  s.state = state;
  s.time_s = time_s;
  int running = 0, restarts = 0, gave_up = 0;
  for (const ChildState& c : sup.children()) {
    running += c.running;
    restarts += c.restarts;
    gave_up += c.finished && c.last_exit != 0;
  }
  s.metrics = {{"children", static_cast<double>(sup.children().size())},
               {"running", static_cast<double>(running)},
               {"restarts", static_cast<double>(restarts)},
               {"failed", static_cast<double>(gave_up)},
               {"actors_planned", static_cast<double>(actors.planned)},
               {"actors_joined", static_cast<double>(actors.joined)},
               {"actors_collecting", static_cast<double>(actors.collecting)},
               {"actors_failed", static_cast<double>(actors.failed)}};
  return s;
}

bool Supervisor::essential_done() const {
  for (const ChildState& c : children_) {
    if (c.spec.essential && c.finished && c.last_exit == 0) return true;
  }
  return false;
}

bool Supervisor::essential_failed() const {
  for (const ChildState& c : children_) {
    if (c.spec.essential && c.finished && c.last_exit != 0) return true;
  }
  return false;
}

}  // namespace dfc::deploy
