// Tests deploy/cli/report_model.{h,cc}: what `dfc report` concludes from a run's files, without
// a run — the phase switch, the evaluations before and after fine-tuning, throughput per phase,
// the replay's counters — and the Markdown it renders.
#include "deploy/cli/report_model.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "learner/config.h"
#include "tests/support/temp_dir.h"

namespace dfc::deploy {
namespace {

logging::CsvTable Csv(const testing::ScopedTempDir& dir, const std::string& name,
                      const std::string& text) {
  const std::string path = dir.path() + "/" + name;
  std::ofstream(path) << text;
  auto t = logging::ReadCsvTable(path);
  EXPECT_TRUE(t.ok()) << t.status().message();
  return std::move(t).value();
}

learner::RunConfig Config() {
  learner::RunConfig c = learner::DefaultRunConfig();
  c.set_env("pointmaze-tworoute-v0");
  c.mutable_agent()->set_agent("dfc");
  return c;
}

TEST(ReportModelTest, AnOfflineToOnlineRunSplitsEvaluationsAndThroughputAtTheSwitch) {
  testing::ScopedTempDir dir;
  const auto eval = Csv(dir, "eval.csv",
                        "step,wall_s,success,return_mean,episodes,online\n"
                        "100,1,40,-50,20,0\n200,2,60,-40,20,0\n300,3,90,-30,20,1\n");
  const auto metrics = Csv(dir, "metrics.csv",
                           "step,wall_s,steps_per_s,online\n"
                           "100,1,50,0\n200,2,70,0\n300,9,10,1\n400,12,14,1\n");
  const ReportModel m = BuildReportModel(
      "/runs/main", Config(), eval, metrics, R"({"offline_steps": 200, "online_steps": 200})",
      "replay: 80000 offline transitions\nreplay: stopped; transitions_inserted 200 rejected 0\n");
  EXPECT_EQ(m.name, "main");
  ASSERT_TRUE(m.online_start.has_value());
  EXPECT_EQ(*m.online_start, 200);
  ASSERT_EQ(m.evals.size(), 3u);
  EXPECT_DOUBLE_EQ(m.success_before, 60);  // the last offline evaluation
  EXPECT_DOUBLE_EQ(m.success_after, 90);
  EXPECT_DOUBLE_EQ(m.steps_per_s_offline, 60);  // rows at steps 100, 200
  EXPECT_DOUBLE_EQ(m.steps_per_s_online, 12);   // rows past the switch
  EXPECT_DOUBLE_EQ(m.wall_s, 12);
  EXPECT_EQ(m.replay_counters, "transitions_inserted 200 rejected 0");
  const std::string md = RenderReport(m, {.success = true, .returns = false, .metrics = true});
  EXPECT_NE(md.find("| offline -> online switch | step 200 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 300 | online | 90.0 | -30.0 | 20 |"), std::string::npos) << md;
  EXPECT_NE(md.find("before online fine-tuning: **60.0 %**; after: **90.0 %**"), std::string::npos);
  EXPECT_NE(md.find("![success](success.png)"), std::string::npos);
  EXPECT_EQ(md.find("![return](return.png)"), std::string::npos);  // not drawn: not linked
  EXPECT_NE(md.find("learner steps/s, online"), std::string::npos);
}

TEST(ReportModelTest, WithoutPhasesTheSwitchIsTheRowBeforeTheFirstOnlineOne) {
  testing::ScopedTempDir dir;
  const auto metrics =
      Csv(dir, "metrics.csv", "step,wall_s,steps_per_s,online\n10,1,5,0\n20,2,5,0\n30,3,1,1\n");
  const ReportModel m = BuildReportModel("/r", Config(), std::nullopt, metrics, "", "");
  ASSERT_TRUE(m.online_start.has_value());
  EXPECT_EQ(*m.online_start, 20);
  EXPECT_FALSE(m.has_evals);
  EXPECT_NE(RenderReport(m, {}).find("No evaluations (eval.csv) in this run."), std::string::npos);
}

TEST(ReportModelTest, AnOfflineOnlyRunHasNoSwitchAndOneThroughput) {
  testing::ScopedTempDir dir;
  const auto metrics = Csv(dir, "metrics.csv", "step,wall_s,steps_per_s\n10,1,5\n20,2,7\n");
  const ReportModel m = BuildReportModel("/r", Config(), std::nullopt, metrics,
                                         R"({"offline_steps": 20, "online_steps": 0})", "");
  EXPECT_FALSE(m.online_start.has_value());
  EXPECT_DOUBLE_EQ(m.steps_per_s_offline, 6);
  const std::string md = RenderReport(m, {});
  EXPECT_NE(md.find("offline only"), std::string::npos);
  EXPECT_EQ(md.find("learner steps/s, online"), std::string::npos);
}

}  // namespace
}  // namespace dfc::deploy
