// Tests deploy/launcher/monitor_view.{h,cc}'s liveness: a status is alive while a participant
// named for its role and id (or, unnamed, with its pid on its host) is on the domain; a gone
// process is shown "gone" and dropped kGoneDropS after its last status; the replay's row shows
// its limiter's time blocked per call. The process table names each process's participant; with
// no status, the table says where it listened and which runs of this host it could watch instead.
#include "deploy/launcher/monitor_view.h"

#include <gtest/gtest.h>

#include "common/nn/isa.h"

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

// The row of `table` that starts with `prefix`, or "".
std::string Line(const std::string& table, const std::string& prefix) {
  std::size_t at = 0;
  while (at < table.size()) {
    const std::size_t end = table.find('\n', at);
    const std::string line = table.substr(at, end - at);
    if (line.rfind(prefix, 0) == 0) return line;
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return "";
}

TEST(MonitorViewTest, TheProcessTableNamesEachProcesssParticipant) {
  const MonitorView view =
      MakeView({Seen("learner", 0, 1, 1), Seen("actor", 4, 1, 2)}, {Named("dfc/run/learner/0/3")});
  const std::string table = FormatTable(view, "title");
  const std::string header = Line(table, "ROLE");
  ASSERT_NE(header.find("NAME"), std::string::npos) << table;
  EXPECT_LT(header.find("AGE_S"), header.find("NAME")) << header;
  EXPECT_NE(Line(table, "learner").find("dfc/run/learner/0/3"), std::string::npos) << table;
  EXPECT_NE(Line(table, "actor").find(" - "), std::string::npos) << table;  // none on the domain
  const auto j = ToJson(view);
  EXPECT_EQ(j["processes"][0]["name"], "dfc/run/learner/0/3");
  EXPECT_EQ(j["processes"][1]["name"], "");
}

TEST(MonitorViewTest, HearingNothingItSaysWhereItListenedAndListsTheRunsOfThisHost) {
  MonitorView view = MakeView({}, {});
  view.listened.domain = 3;
  view.listened.run_index = "/state/dfc/runs.jsonl";
  view.listened.runs = {{.dir = "/runs/b", .domain = 5, .tag = "dfc-b", .env = "ant-xy-v0"},
                        {.dir = "/runs/a", .domain = 0, .tag = "", .env = ""}};
  const std::string untagged = FormatTable(view, "title");
  EXPECT_NE(untagged.find("no dfc status seen (yet) on domain 3, no tag"), std::string::npos)
      << untagged;
  EXPECT_NE(untagged.find("/state/dfc/runs.jsonl"), std::string::npos) << untagged;
  EXPECT_NE(Line(untagged, "/runs/b").find("ant-xy-v0"), std::string::npos) << untagged;
  EXPECT_NE(Line(untagged, "/runs/b").find("dfc monitor --domain 5 --tag dfc-b"), std::string::npos)
      << untagged;
  EXPECT_NE(Line(untagged, "/runs/a").find("dfc monitor --domain 0"), std::string::npos);
  EXPECT_EQ(Line(untagged, "/runs/a").find("--tag"), std::string::npos) << untagged;
  EXPECT_LT(untagged.find("/runs/b"), untagged.find("/runs/a")) << "the order given: newest first";

  view.listened.tag = "dfc-x";
  view.listened.runs.clear();
  const std::string tagged = FormatTable(view, "title");
  EXPECT_NE(tagged.find("on domain 3, tag dfc-x"), std::string::npos) << tagged;
  EXPECT_NE(tagged.find("no runs recorded on this host in /state/dfc/runs.jsonl"),
            std::string::npos)
      << tagged;
}

// The replay's write-ahead log (its size and sync lag) and each actor's re-sent batches: what a
// user watches to see that nothing is being lost (docs/monitoring.md).
TEST(MonitorViewTest, TheReplayRowShowsItsLogAndTheActorRowItsResentBatches) {
  SeenStatus replay = Seen("replay", 0, 1, 0);
  replay.status.metrics = {{"size", 100}, {"wal", 1}, {"wal_bytes", 12.34e6}, {"wal_lag_ms", 7}};
  SeenStatus actor = Seen("actor", 4, 2, 0);
  actor.status.metrics = {{"success", 50}, {"weights_age_s", 1.5}, {"resent", 37}};
  SeenStatus no_log = Seen("replay", 1, 3, 0);
  no_log.status.metrics = {{"size", 100}, {"wal", 0}, {"wal_bytes", 0}, {"wal_lag_ms", 0}};
  const std::string table = FormatTable(
      MakeView({replay, actor, no_log},
               {Named("dfc/t/replay/0/0"), Named("dfc/t/actor/4/0"), Named("dfc/t/replay/1/0")}),
      "title");
  EXPECT_NE(table.find("size=100 wal=12.3MB wal_lag=7ms"), std::string::npos) << table;
  EXPECT_NE(table.find("success=50.0% weights_age=1.5s resent=37"), std::string::npos) << table;
  // Without the log, the replay's row says nothing about one.
  EXPECT_EQ(Line(table, "replay  1").find("wal"), std::string::npos) << table;
}

// The learner's and the actors' rows say what their gradient-free products run: kernel set and
// precision (the statuses' kernel_set and bf16 metrics); a status without them shows nothing.
TEST(MonitorViewTest, LearnerAndActorRowsShowTheirKernelSetAndPrecision) {
  SeenStatus learner = Seen("learner", 0, 1, 0);
  learner.status.metrics = {{"actor_loss", 0.5},
                            {"bf16", 1},
                            {"kernel_set", static_cast<double>(nn::KernelIsa::kAvx512)}};
  SeenStatus actor = Seen("actor", 4, 2, 0);
  actor.status.metrics = {
      {"success", 50}, {"bf16", 0}, {"kernel_set", static_cast<double>(nn::KernelIsa::kAvx2)}};
  SeenStatus old = Seen("actor", 5, 3, 0);
  old.status.metrics = {{"success", 25}};
  const std::string table = FormatTable(
      MakeView({learner, actor, old},
               {Named("dfc/t/learner/0/0"), Named("dfc/t/actor/4/0"), Named("dfc/t/actor/5/0")}),
      "title");
  EXPECT_NE(table.find("actor=0.5 matmul=avx512/bf16_inference"), std::string::npos) << table;
  EXPECT_NE(table.find("success=50.0% matmul=avx2/fp32"), std::string::npos) << table;
  const std::size_t row = table.find("success=25.0%");
  ASSERT_NE(row, std::string::npos) << table;
  EXPECT_EQ(table.substr(row, table.find('\n', row) - row).find("matmul"), std::string::npos)
      << table;
}

}  // namespace
}  // namespace dfc::deploy
