// SentLog: an actor's record of what it sent (dfc actor --sent-log; docs/running.md, "Nothing
// lost on kill -9"): one text line per batch, when it is first sent,
//
//   <actor_id> <incarnation> <seq> <rows> <episode_done>
//
// episode_done is 1 when the batch's last row ended an episode (terminal or truncated), else 0.
// The file is opened for appending (a restarted actor's incarnations follow its earlier ones)
// and each line is flushed to the kernel as it is written (fflush, no fsync): it survives a
// kill -9 of the replay or of the actor itself, not a crash of the host. Tests compare it with
// what the replay holds.
//
// Owns the open file. Thread-safety: none; the actor's one thread.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "common/status.h"
#include "common/transport/messages.h"

namespace dfc::actor {

class SentLog {
 public:
  // Opens (creates, with its parent directories) `path` for appending.
  static StatusOr<std::unique_ptr<SentLog>> Open(const std::string& path);
  ~SentLog();

  // Appends the batch's line; an error names the file and errno's text.
  Status Record(const transport::TransitionBatch& batch);

 private:
  SentLog(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}
  std::string path_;
  std::FILE* file_;
};

}  // namespace dfc::actor
