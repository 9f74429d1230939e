// UsableCores and ChooseLearnerThreads: how many OpenMP threads the learner's math gets, from the
// cores this process may run on and the other dfc processes `dfc launch` started beside it.
//
// The rule (docs/running.md, "Threads"), first that applies:
//   1. the config's `threads` when > 0 (`--set threads=N`, `dfc launch --learner-threads N`): the
//      user's number, even above the usable cores (the reason then says so);
//   2. else OMP_NUM_THREADS when it is set to a positive number (its first level);
//   3. else the usable cores less one core per whole group of kActorsPerReservedCore actors on
//      this host, never fewer than 1 (LearnerThreads). The replay is not counted.
// Why the actors count for so little: online, the replay's rate limiter paces them to one
// transition per learner step (UTD 1: one env step and one 1-row policy forward, ~15 us, per
// learner step of several ms), and offline they wait; in the main job each actor used ~1 % of a
// core and the replay ~3 %, while the learner's 2-thread step is 1.5-1.9x its 1-thread one. So 2
// actors on 2 cores leave the learner both cores; a core is kept back per 4 actors (their polling,
// heavier envs, the evaluation bursts).
//
// Header-only; no DDS, no state.
// Thread-safety: every function is safe to call from any thread; UsableCores reads the calling
// thread's affinity mask (sched_getaffinity(0)), which a new process inherits from the thread
// that forked it.
#pragma once

#include <sched.h>

#include <algorithm>
#include <string>
#include <thread>

namespace dfc {

// The cores the calling thread may run on: the size of its affinity mask (taskset, cgroup
// cpusets, docker --cpuset-cpus), or std::thread::hardware_concurrency() where the mask cannot
// be read; at least 1. CPU quotas (docker --cpus, cgroup cpu.max) are not seen: pin the cores or
// pass --set threads=N there.
inline int UsableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// The other dfc roles sharing this host's cores with the learner, as `dfc launch` started them.
struct HostRoles {
  int actors = 0;       // `dfc actor` processes on this host
  bool replay = false;  // the `dfc replay` server on this host
};

// How many actors on the host keep one core back from the learner (see the file comment).
inline constexpr int kActorsPerReservedCore = 4;

// Rule 3 alone: the usable cores less floor(actors / kActorsPerReservedCore), at least 1.
inline int LearnerThreads(int usable_cores, const HostRoles& host) {
  const int reserved = std::max(0, host.actors) / kActorsPerReservedCore;
  return std::max(1, std::max(1, usable_cores) - reserved);
}

// OMP_NUM_THREADS's first level ("4" or the 4 of "4,2") when it is a number in 1..4096, else 0.
inline int ParseOmpNumThreads(const char* value) {
  if (value == nullptr) return 0;
  long n = 0;
  const char* p = value;
  for (; *p >= '0' && *p <= '9'; ++p) {
    n = n * 10 + (*p - '0');
    if (n > 4096) return 0;
  }
  if (p == value || (*p != '\0' && *p != ',')) return 0;
  return static_cast<int>(n);
}

struct ThreadChoice {
  int threads = 1;
  std::string reason;  // for the log line: "1 OpenMP thread (2 usable cores, ...)"
};

// The whole rule. `requested`: the config's `threads` (0 = choose); `omp_num_threads`: the
// value of OMP_NUM_THREADS, or nullptr when unset (a value that is not a positive integer counts
// as unset); `what`: the role, for the reason ("learner", "train").
inline ThreadChoice ChooseLearnerThreads(int requested, const char* omp_num_threads,
                                         int usable_cores, const HostRoles& host) {
  const auto plural = [](int n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  std::string roles = plural(std::max(0, host.actors), "actor", "actors");
  if (host.replay) roles += " and the replay";
  const std::string cores = plural(usable_cores, "usable core", "usable cores");
  ThreadChoice c;
  if (requested > 0) {
    c.threads = requested;
    c.reason = "set by threads=" + std::to_string(requested) + "; " + cores +
               (requested > usable_cores ? ", so threads will share cores" : "");
  } else if (ParseOmpNumThreads(omp_num_threads) > 0) {
    c.threads = ParseOmpNumThreads(omp_num_threads);
    c.reason = "from OMP_NUM_THREADS; " + cores + "; override with --set threads=N";
  } else {
    c.threads = LearnerThreads(usable_cores, host);
    c.reason = cores + ", " + roles + " on this host; override with --set threads=N";
  }
  c.reason = plural(c.threads, "OpenMP thread", "OpenMP threads") + " (" + c.reason + ")";
  return c;
}

}  // namespace dfc
