// StatusBoard: what `dfc monitor` knows about dfc's processes: the newest ProcessStatus per
// (role, id), as dfc_status keeps it (keep-last 1 per key), with the local time it arrived.
//
// The age it reports is local: the time since this monitor received the status, not since the
// process wrote it (statuses carry no wall clock that two hosts agree on). A process publishes its
// status every second or so, so an age well above that means the process is stuck or gone; a
// status the monitor got at startup (transient-local) starts at age 0 whatever its real age.
// Entries are never dropped: a dead process stays with a growing age, which is the point.
// Thread-safety: none; one thread updates and reads it.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/transport/messages.h"

namespace dfc::deploy {

struct SeenStatus {
  transport::ProcessStatus status;
  double age_s = 0;  // seconds since it arrived
};

class StatusBoard {
 public:
  using Clock = std::chrono::steady_clock;

  // Keeps each status (moved out of `received`), replacing the one of the same (role, id); of two
  // with one key in `received`, the later wins.
  void Update(std::vector<transport::ProcessStatus>& received, Clock::time_point now);

  // Every process seen, ordered launcher, replay, learner, actor, then other roles by name; by id
  // within a role.
  std::vector<SeenStatus> Snapshot(Clock::time_point now) const;

 private:
  struct Entry {
    transport::ProcessStatus status;
    Clock::time_point received;
  };
  std::map<std::pair<std::string, std::uint32_t>, Entry> entries_;  // key: (role, id)
};

}  // namespace dfc::deploy
