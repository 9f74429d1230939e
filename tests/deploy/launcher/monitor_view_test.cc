// Tests deploy/launcher/monitor_view.{h,cc}'s liveness: a status is alive while a participant
// named for its role and id (or, unnamed, with its pid on its host) is on the domain; a gone
// process is shown "gone" and dropped kGoneDropS after its last status.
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

}  // namespace
}  // namespace dfc::deploy
