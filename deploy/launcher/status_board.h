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

// The actors of one id range as a board has seen them: `dfc launch` reports "actors 28/40
// collecting" from it, and its own status row carries the same counts.
struct ActorTally {
  int planned = 0;     // the plan's actors on this host (the range's size)
  int joined = 0;      // of them, those whose status has been seen
  int collecting = 0;  // of those, the ones whose last state was running or throttled
  int failed = 0;      // given up by the supervisor (filled in by the launcher)
};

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

  // The actors with ids first_id .. first_id + count - 1 (other hosts' actors are not counted):
  // joined = seen at least once, collecting = last seen running or throttled (throttled actors
  // collect too, paced by the replay's rate limiter).
  ActorTally Actors(std::uint32_t first_id, int count) const;
  // Whether a process of `role` (any id) has been seen.
  bool Seen(const std::string& role) const;

 private:
  struct Entry {
    transport::ProcessStatus status;
    Clock::time_point received;
  };
  std::map<std::pair<std::string, std::uint32_t>, Entry> entries_;  // key: (role, id)
};

}  // namespace dfc::deploy
