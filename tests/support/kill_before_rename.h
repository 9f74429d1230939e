// RunKilledBeforeRename: runs a writer in a forked child process whose atomic write SIGKILLs it
// between the write and the rename (the DFC_TEST_KILL_BEFORE_RENAME hook of common/atomic_file.h),
// so a test can check what a writer killed at the worst moment leaves on disk. Returns "killed"
// when the child died of SIGKILL, else how it ended (the writer never reached its rename, or
// returned).
//
// Thread-safety: call from a single-threaded test (fork copies only the calling thread).
#pragma once

#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <string>

#include "common/status.h"

namespace dfc::testing {

inline std::string RunKilledBeforeRename(const std::string& destination,
                                         const std::function<Status()>& write) {
  const pid_t pid = ::fork();
  if (pid < 0) return "fork failed";
  if (pid == 0) {
    ::setenv("DFC_TEST_KILL_BEFORE_RENAME", destination.c_str(), 1);
    const Status s = write();
    ::_exit(s.ok() ? 0 : 1);  // not killed: the hook did not fire
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return "waitpid failed";
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) return "killed";
  if (WIFSIGNALED(status)) return "died of signal " + std::to_string(WTERMSIG(status));
  return WEXITSTATUS(status) == 0 ? "returned ok" : "returned an error";
}

}  // namespace dfc::testing
