// Supervisor: starts the run's processes (this same binary with a role's arguments), gives each
// its own log file, watches them, and restarts the ones that die unexpectedly: an actor with its
// incarnation bumped (the replay then treats it as a new stream), the learner with --resume, the
// replay as it was (it restores its snapshot). Stop() sends SIGTERM to every child, waits, and
// SIGKILLs what is left after the grace period.
//
// A child that fails the same way again and again is given up, not restarted for ever: after
// `max_same_failures` failures in a row with the same exit code and the same last line in its log
// (a config that leaves it no participant index, a missing file), without having run well
// (`ran_well_s`) in between, it is marked failed with that line. Restarts after quick failures
// back off (0, 0.25, 0.5, 1, 2 ... up to 8 s), so a crash loop costs little while it lasts.
//
// Children inherit only stdin and their log (as stdout and stderr), no other file descriptor of
// the launcher's, and OMP_WAIT_POLICY=passive: several OpenMP processes on a few cores spin-wait
// each other to a crawl otherwise (measured 10-100x slowdowns on 2 cores).
//
// Thread-safety: none; the launcher's main thread drives it.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/transport/messages.h"
#include "deploy/launcher/status_board.h"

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
  // Identical failures in a row after which the child is marked failed (0: never).
  int max_same_failures = 5;
  // A child that ran this long before it died ran well: its failure streak starts over.
  double ran_well_s = 30.0;
};

struct ChildState {
  ChildSpec spec;
  pid_t pid = -1;
  std::uint32_t incarnation = 0;
  int restarts = 0;
  bool running = false;
  bool finished = false;  // exited 0 (or gave up restarting)
  int last_exit = 0;      // exit code, or 128 + signal
  // Failed for good: the same failure max_same_failures times in a row (also finished).
  bool failed = false;
  std::string last_error;         // the last non-empty line of its log when it last died
  int failed_exit = 0;            // the exit code it last died with (last_exit of that failure)
  std::string last_error_before;  // the line before it from the same incarnation ("" if none)
  long long log_offset = 0;       // the log's size when the current incarnation started
  int same_failures = 0;          // identical failures in a row, without running well in between
  int quick_failures = 0;         // failures in a row without running well: the restart backoff
  bool restart_pending = false;   // waiting out the backoff; restarted by a later Poll
  std::chrono::steady_clock::time_point started{}, restart_at{};
};

class Supervisor;

// The launcher's own row in dfc_status (role "launcher"): its children, how many run, their
// restarts so far, and its actors as it reports them (planned, joined, collecting, failed: the
// "actors 28/40 collecting" line). Pure: `dfc launch` publishes it every second and `dfc
// monitor` shows it first.
transport::ProcessStatus LauncherStatus(const Supervisor& sup, const std::string& state,
                                        const std::string& host, int pid, double time_s,
                                        const ActorTally& actors = {});

class Supervisor {
 public:
  Supervisor(std::string program, std::string log_dir);
  ~Supervisor();

  Status Start(const ChildSpec& spec);
  // Reaps exited children, restarts the ones that died (unless stopping; after the backoff, by a
  // later Poll), marks failed the ones that keep failing alike. Returns the lines to report
  // ("actor-1 was killed by signal 9; restarted (incarnation 2, ...)", "actor-31 failed 5 times
  // in a row: <its last log line>").
  std::vector<std::string> Poll();
  // SIGTERM to all, SIGKILL after `grace_s`.
  void Stop(double grace_s = 10.0);

  const std::vector<ChildState>& children() const { return children_; }
  // The essential child exited 0.
  bool essential_done() const;
  // The essential child failed for good (out of restarts, or failed).
  bool essential_failed() const;

  // The restart delay after `quick_failures` failures in a row (0 for the first).
  static double BackoffSeconds(int quick_failures);

 private:
  Status Spawn(ChildState& c, bool restart);

  std::string program_;
  std::string log_dir_;
  std::vector<ChildState> children_;
  bool stopping_ = false;
};

}  // namespace dfc::deploy
