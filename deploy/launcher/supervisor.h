// Supervisor: starts the run's processes (this same binary with a role's arguments), gives each
// its own log file, watches them, and restarts the ones that die unexpectedly: an actor with its
// incarnation bumped (the replay then treats it as a new stream), the learner with --resume, the
// replay as it was (it restores its snapshot). Stop() sends SIGTERM to every child, waits, and
// SIGKILLs what is left after the grace period.
//
// Children inherit OMP_WAIT_POLICY=passive: several OpenMP processes on a few cores spin-wait
// each other to a crawl otherwise (measured 10-100x slowdowns on 2 cores).
//
// Thread-safety: none; the launcher's main thread drives it.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/transport/messages.h"

namespace dfc::deploy {

struct ChildSpec {
  std::string name;               // "replay", "learner", "actor-3": the log is LOG_DIR/<name>.log
  std::vector<std::string> args;  // after the program name, e.g. {"actor", "--env", ...}
  // Restart policy: extra arguments a restart adds (learner: --resume), whether the incarnation
  // is passed as --incarnation K (actors), and how many restarts are allowed.
  std::vector<std::string> restart_args;
  bool pass_incarnation = false;
  int max_restarts = 10;
  bool essential = false;  // the run ends when it exits 0 (the learner)
};

struct ChildState {
  ChildSpec spec;
  pid_t pid = -1;
  std::uint32_t incarnation = 0;
  int restarts = 0;
  bool running = false;
  bool finished = false;  // exited 0 (or gave up restarting)
  int last_exit = 0;      // exit code, or 128 + signal
};

class Supervisor;

// The launcher's own row in dfc_status (role "launcher"): its children, how many run, their
// restarts so far. Pure: `dfc launch` publishes it every second and `dfc monitor` shows it first.
transport::ProcessStatus LauncherStatus(const Supervisor& sup, const std::string& state,
                                        const std::string& host, int pid, double time_s);

class Supervisor {
 public:
  Supervisor(std::string program, std::string log_dir);
  ~Supervisor();

  Status Start(const ChildSpec& spec);
  // Reaps exited children, restarts the ones that died (unless stopping). Returns the lines to
  // report ("actor-1 died (signal 9); restarted as incarnation 2").
  std::vector<std::string> Poll();
  // SIGTERM to all, SIGKILL after `grace_s`.
  void Stop(double grace_s = 10.0);

  const std::vector<ChildState>& children() const { return children_; }
  // The essential child exited 0.
  bool essential_done() const;
  // The essential child failed for good (out of restarts).
  bool essential_failed() const;

 private:
  Status Spawn(ChildState& c, bool restart);

  std::string program_;
  std::string log_dir_;
  std::vector<ChildState> children_;
  bool stopping_ = false;
};

}  // namespace dfc::deploy
