// Tests deploy/launcher/status_board.{h,cc}: the newest status per (role, id), local ages, and
// the order `dfc monitor` shows processes in; a process that went quiet stays, ageing.
#include "deploy/launcher/status_board.h"

#include <gtest/gtest.h>

#include <vector>

namespace dfc::deploy {
namespace {

transport::ProcessStatus Status(const char* role, std::uint32_t id, std::int64_t steps) {
  transport::ProcessStatus s;
  s.role = role;
  s.id = id;
  s.steps = steps;
  return s;
}

TEST(StatusBoardTest, KeepsTheNewestPerProcessInRoleOrderWithLocalAges) {
  using std::chrono::seconds;
  StatusBoard board;
  const StatusBoard::Clock::time_point t0{};
  std::vector<transport::ProcessStatus> first = {Status("actor", 1, 5), Status("learner", 0, 10),
                                                 Status("actor", 0, 3), Status("replay", 0, 1)};
  board.Update(first, t0);
  std::vector<transport::ProcessStatus> second = {Status("learner", 0, 11),
                                                  Status("learner", 0, 12)};
  board.Update(second, t0 + seconds(4));
  const std::vector<SeenStatus> seen = board.Snapshot(t0 + seconds(5));
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0].status.role, "replay");
  EXPECT_EQ(seen[1].status.role, "learner");
  EXPECT_EQ(seen[1].status.steps, 12);  // the later of two with one key
  EXPECT_DOUBLE_EQ(seen[1].age_s, 1.0);
  EXPECT_EQ(seen[2].status.id, 0u);  // actors by id
  EXPECT_EQ(seen[3].status.id, 1u);
  EXPECT_DOUBLE_EQ(seen[3].age_s, 5.0);  // quiet since t0: still shown, ageing
}

// What `dfc launch` reports as "actors J/P collecting": its own id range only, joined = seen,
// collecting = last seen running or throttled.
TEST(StatusBoardTest, CountsTheActorsOfAnIdRangeThatJoinedAndCollect) {
  StatusBoard board;
  std::vector<transport::ProcessStatus> received;
  for (std::uint32_t id : {9u, 10u, 11u, 12u, 14u, 16u}) received.push_back(Status("actor", id, 0));
  received[1].state = "running";
  received[2].state = "throttled";
  received[3].state = "stale";
  received[4].state = "running";
  received.push_back(Status("learner", 10, 0));
  received.push_back(Status("launcher", 12, 0));
  board.Update(received, StatusBoard::Clock::now());
  const ActorTally t = board.Actors(10, 6);  // ids 10..15
  EXPECT_EQ(t.planned, 6);
  EXPECT_EQ(t.joined, 4);      // 10, 11, 12, 14: not 9 or 16 (another host's), not the learner
  EXPECT_EQ(t.collecting, 3);  // 10, 11, 14; 12 is stale
  EXPECT_EQ(t.failed, 0);
  EXPECT_EQ(board.Actors(0, 0).joined, 0);
  EXPECT_TRUE(board.Seen("learner"));
  EXPECT_FALSE(board.Seen("replay"));
}

}  // namespace
}  // namespace dfc::deploy
