// Tests deploy/launcher/monitor_view.{h,cc}'s liveness: a status is alive while a participant
// named for its role and id (or, unnamed, with its pid on its host) is on the domain; a gone
// process is shown "gone" and dropped kGoneDropS after its last status; the replay's row shows
// its limiter's time blocked per call.
#include "deploy/launcher/monitor_view.h"

#include <gtest/gtest.h>

namespace dfc::deploy {
namespace {

SeenStatus Seen(const char* role, std::uint32_t id, int pid, double age_s) {
  SeenStatus s;
  s.status.role = role;
  s.status.id = id;
  s.status.pid = pid;
  s.status.host = "h";
  s.status.state = "running";
  s.age_s = age_s;
  return s;
}

dds::ParticipantInfo Named(const std::string& name) {
  dds::ParticipantInfo p;
  p.name = name;
  p.pid = 999;
  p.host = "h";
  return p;
}

TEST(MonitorViewTest, AliveWhileAParticipantOfThatRoleAndIdIsThere) {
  const std::vector<dds::ParticipantInfo> participants = {Named("dfc/a/b/actor/3/1"),
                                                          Named("dfc/a/b/learner/0/0")};
  EXPECT_TRUE(Alive(Seen("actor", 3, 1, 0), participants));  // a tag with '/' in it
  EXPECT_TRUE(Alive(Seen("learner", 0, 1, 0), participants));
  EXPECT_FALSE(Alive(Seen("actor", 13, 1, 0), participants));  // not "actor/3"'s suffix
  EXPECT_FALSE(Alive(Seen("replay", 0, 1, 0), participants));
  dds::ParticipantInfo unnamed;
  unnamed.pid = 77;
  unnamed.host = "h";
  EXPECT_TRUE(Alive(Seen("replay", 0, 77, 0), {unnamed}));
}

TEST(MonitorViewTest, GoneProcessesShowGoneThenAreDropped) {
  const MonitorView view = MakeView(
      {Seen("learner", 0, 1, 1), Seen("actor", 1, 1, 5), Seen("actor", 2, 1, kGoneDropS + 1)},
      {Named("dfc/t/learner/0/0")});
  ASSERT_EQ(view.processes.size(), 2u);  // actor 2: gone for longer than kGoneDropS
  const std::string table = FormatTable(view, "title");
  EXPECT_NE(table.find("gone"), std::string::npos) << table;
  EXPECT_NE(table.find("running"), std::string::npos) << table;
  const auto j = ToJson(view);
  EXPECT_EQ(j["processes"][0]["alive"], true);
  EXPECT_EQ(j["processes"][1]["alive"], false);
}

TEST(MonitorViewTest, TheReplayRowShowsTheLimitersTimeBlockedPerCall) {
  SeenStatus replay = Seen("replay", 0, 1, 0);
  // 3 insert calls, 0.3 s blocked in all; 9 sample calls and one held now, 0.05 s blocked.
  replay.status.metrics = {{"limiter_cursor", 20},        {"limiter_insert_calls", 3},
                           {"limiter_insert_limited", 1}, {"limiter_insert_blocked_s", 0.3},
                           {"limiter_insert_pending", 0}, {"limiter_sample_calls", 9},
                           {"limiter_sample_limited", 4}, {"limiter_sample_blocked_s", 0.05},
                           {"limiter_sample_pending", 1}};
  const std::string table = FormatTable(MakeView({replay}, {Named("dfc/t/replay/0/0")}), "title");
  EXPECT_NE(table.find("cursor=20 insert_blocked=100ms/call sample_blocked=5ms/call(held)"),
            std::string::npos)
      << table;
  // A replay from before the counters (no such metrics) shows none.
  SeenStatus old = Seen("replay", 0, 1, 0);
  old.status.metrics = {{"limiter_cursor", 20}};
  const std::string plain = FormatTable(MakeView({old}, {Named("dfc/t/replay/0/0")}), "title");
  EXPECT_EQ(plain.find("blocked"), std::string::npos) << plain;
}

}  // namespace
}  // namespace dfc::deploy
