#include "deploy/launcher/supervisor.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <thread>

namespace dfc::deploy {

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
    ::setpgid(0, 0);
    ::setenv("OMP_WAIT_POLICY", "passive", 0);
    ::execv(program_.c_str(), argv.data());
    std::fprintf(stderr, "exec %s: %s\n", program_.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fd);
  c.pid = pid;
  c.running = true;
  return Status::Ok();
}

std::vector<std::string> Supervisor::Poll() {
  std::vector<std::string> report;
  for (ChildState& c : children_) {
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
    if (c.restarts >= c.spec.max_restarts) {
      c.finished = true;
      report.push_back(c.spec.name + " " + how + "; out of restarts (" +
                       std::to_string(c.spec.max_restarts) + "), not restarted");
      continue;
    }
    ++c.restarts;
    ++c.incarnation;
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
                                        const std::string& host, int pid, double time_s) {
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
               {"failed", static_cast<double>(gave_up)}};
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
