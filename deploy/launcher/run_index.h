// The per-user index of the runs `dfc launch` started: one JSON line per launch (directory,
// domain, tag, env, host, pid, start time) in $XDG_STATE_HOME/dfc/runs.jsonl (the XDG default
// ~/.local/state/dfc/runs.jsonl), so that `dfc monitor` can list the runs of this host and the
// --domain / --tag that reach each one (docs/monitoring.md).
//
// A record is appended with a single write(2) to the file opened O_APPEND: concurrent launches
// each add whole lines, and a reader never sees a line of two writers mixed. A line that does not
// parse (a crash mid-write on a full disk) is skipped by the reader, never an error.
// Thread-safety: pure functions of the file; safe from any thread and any number of processes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::deploy {

struct RunRecord {
  std::string dir;  // absolute run directory
  int domain = 0;
  std::string tag;
  std::string env;
  std::string host;
  std::int64_t pid = 0;
  std::int64_t started_unix_s = 0;
};

// $XDG_STATE_HOME/dfc/runs.jsonl when XDG_STATE_HOME is an absolute path (the XDG rule), else
// $HOME/.local/state/dfc/runs.jsonl; empty when neither is set.
std::string RunIndexPath();

// Appends `record` to `path` (creating its directories, mode 0700 as XDG asks).
Status AppendRunRecord(const std::string& path, const RunRecord& record);

// The records in `path`, oldest first; none when the file does not exist. Errors only when the
// file exists but cannot be read.
StatusOr<std::vector<RunRecord>> ReadRunIndex(const std::string& path);

// The newest record per run directory on `host`, newest first, at most `limit`.
std::vector<RunRecord> RecentRunsOn(const std::vector<RunRecord>& records, const std::string& host,
                                    std::size_t limit);

}  // namespace dfc::deploy
