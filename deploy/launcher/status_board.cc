#include "deploy/launcher/status_board.h"

#include <algorithm>
#include <tuple>

namespace dfc::deploy {
namespace {

// The order a run's processes are read in: the supervisor, the data, its consumer, its producers.
int RoleRank(const std::string& role) {
  static const char* const kRoles[] = {"launcher", "replay", "learner", "actor"};
  for (int i = 0; i < 4; ++i) {
    if (role == kRoles[i]) return i;
  }
  return 4;
}

}  // namespace

void StatusBoard::Update(std::vector<transport::ProcessStatus>& received, Clock::time_point now) {
  for (transport::ProcessStatus& s : received) {
    auto key = std::make_pair(s.role, s.id);
    entries_.insert_or_assign(std::move(key), Entry{std::move(s), now});
  }
}

std::vector<SeenStatus> StatusBoard::Snapshot(Clock::time_point now) const {
  std::vector<SeenStatus> out;
  out.reserve(entries_.size());
  for (const auto& [key, entry] : entries_) {
    out.push_back({entry.status, std::chrono::duration<double>(now - entry.received).count()});
  }
  std::sort(out.begin(), out.end(), [](const SeenStatus& a, const SeenStatus& b) {
    return std::make_tuple(RoleRank(a.status.role), a.status.role, a.status.id) <
           std::make_tuple(RoleRank(b.status.role), b.status.role, b.status.id);
  });
  return out;
}

ActorTally StatusBoard::Actors(std::uint32_t first_id, int count) const {
  ActorTally t;
  t.planned = count;
  const auto begin = entries_.lower_bound({"actor", first_id});
  for (auto it = begin; it != entries_.end() && it->first.first == "actor" &&
                        it->first.second < first_id + static_cast<std::uint32_t>(count);
       ++it) {
    ++t.joined;
    const std::string& state = it->second.status.state;
    t.collecting += state == "running" || state == "throttled";
  }
  return t;
}

bool StatusBoard::Seen(const std::string& role) const {
  const auto it = entries_.lower_bound({role, 0});
  return it != entries_.end() && it->first.first == role;
}

}  // namespace dfc::deploy
