// `dfc bench dds` as a user runs it, at tiny sizes: the learner case (a `dfc replay` process
// feeding learner::LearnerProcess, beside the in-process table) and the actors case (`dfc actor`
// processes collecting into the bench) print one JSON object per thread count / actor count with
// the documented fields. No timing assertions: the figures only have to be there and positive.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/run_dfc.h"

namespace {

using dfc::testing::CommandResult;

CommandResult RunDfc(const std::string& args) { return dfc::testing::RunCommand(DFC_BINARY, args); }

std::vector<nlohmann::json> JsonLines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

void ExpectPositive(const nlohmann::json& j, const char* key) {
  ASSERT_TRUE(j.contains(key)) << key << " missing in " << j.dump();
  ASSERT_TRUE(j.at(key).is_number()) << key << " in " << j.dump();
  EXPECT_GT(j.at(key).get<double>(), 0.0) << key << " in " << j.dump();
}

TEST(BenchDdsCliTest, LearnerAndActorCasesPrintTheirFields) {
  const CommandResult run = RunDfc(
      "bench dds --json --cases learner,actors --learner-steps 20 --warmup-steps 5 --rounds 1 "
      "--replay-rows 2000 --set hidden_dims=16,16 --set batch_size=16 --threads 1,2 "
      "--actor-counts 1,2 --actor-seconds 0.5");
  ASSERT_EQ(run.exit_code, 0) << run.output << run.stdout_text;
  const std::vector<nlohmann::json> lines = JsonLines(run.stdout_text);
  std::vector<int> threads, actors;
  for (const nlohmann::json& j : lines) {
    const std::string c = j.at("case").get<std::string>();
    if (c == "learner_remote_replay") {
      threads.push_back(j.at("threads").get<int>());
      EXPECT_EQ(j.at("agent"), "fql");
      EXPECT_EQ(j.at("hidden"), (std::vector<int>{16, 16}));
      EXPECT_EQ(j.at("batch_size"), 16);
      EXPECT_EQ(j.at("steps"), 20);  // a multiple of the warm-up already
      for (const char* key : {"local_steps_per_s", "remote_steps_per_s", "ratio", "target_ratio"}) {
        ExpectPositive(j, key);
      }
    } else if (c == "actors") {
      actors.push_back(j.at("actors").get<int>());
      EXPECT_EQ(j.at("policy_hidden"), (std::vector<int>{16, 16}));
      for (const char* key :
           {"transitions", "aggregate_steps_per_s", "per_actor_steps_per_s",
            "bare_loop_steps_per_s", "aggregate_vs_bare_loop", "per_actor_vs_bare_loop", "cores"}) {
        ExpectPositive(j, key);
      }
      // An actor the scheduler starved for the whole short window reads 0: not an error.
      EXPECT_GE(j.at("slowest_actor_steps_per_s").get<double>(), 0.0);
    } else {
      ADD_FAILURE() << "a case that was not asked for: " << j.dump();
    }
  }
  EXPECT_EQ(threads, (std::vector<int>{1, 2}));
  EXPECT_EQ(actors, (std::vector<int>{1, 2}));
}

// With --security every transport case and the learner case run secured too, in the same run.
TEST(BenchDdsCliTest, SecurityMeasuresEachCaseSecuredBesideUnsecured) {
  const CommandResult run = RunDfc(
      "bench dds --json --security --cases latency,batches,learner --sends 3 --seconds 0.3 "
      "--learner-steps 20 --warmup-steps 5 --rounds 1 --replay-rows 2000 --set hidden_dims=16,16 "
      "--set batch_size=16 --threads 1");
  ASSERT_EQ(run.exit_code, 0) << run.output << run.stdout_text;
  std::vector<std::string> secured;
  int learner_lines = 0;
  for (const nlohmann::json& j : JsonLines(run.stdout_text)) {
    const std::string c = j.at("case").get<std::string>();
    if (c == "learner_remote_replay") {
      ++learner_lines;
      for (const char* key : {"remote_steps_per_s", "secured_steps_per_s", "secured_ratio"}) {
        ExpectPositive(j, key);
      }
    } else if (j.at("config") == "secured") {
      secured.push_back(c);
      if (c == "policy_latency") {
        EXPECT_EQ(j.at("timeouts"), 0) << j.dump();
        ExpectPositive(j, "median_ms");
      } else {
        ExpectPositive(j, "received_per_s");
      }
    }
  }
  EXPECT_EQ(secured,
            (std::vector<std::string>{"policy_latency", "transition_batches", "sample_batches"}));
  EXPECT_EQ(learner_lines, 1);
}

// The batches case measures the tuned transition stream again with the reader appending each
// batch to the write-ahead log, at the group-fsync settings given, beside the log-off stream.
TEST(BenchDdsCliTest, BatchesMeasureTheTransitionStreamWithTheWriteAheadLogToo) {
  const CommandResult run = RunDfc(
      "bench dds --json --cases batches --seconds 0.3 --wal-sync-ms 5 --wal-sync-records 16");
  ASSERT_EQ(run.exit_code, 0) << run.output << run.stdout_text;
  std::vector<std::string> seen;
  std::vector<std::vector<int>> logged;  // rows, obs, action of each log case
  for (const nlohmann::json& j : JsonLines(run.stdout_text)) {
    const std::string c = j.at("case").get<std::string>();
    seen.push_back(c + "/" + j.at("config").get<std::string>());
    ExpectPositive(j, "received_per_s");
    if (c == "transition_batches_wal") {
      ExpectPositive(j, "vs_log_off");
      ExpectPositive(j, "fsyncs_per_s");
      ExpectPositive(j, "mean_fsync_ms");
      EXPECT_EQ(j.at("sync_every_ms"), 5.0);
      EXPECT_EQ(j.at("sync_every_records"), 16);
      EXPECT_EQ(j.at("sync_thread"), true);
      logged.push_back(
          {j.at("rows").get<int>(), j.at("obs_dim").get<int>(), j.at("action_dim").get<int>()});
    }
  }
  EXPECT_EQ(seen, (std::vector<std::string>{
                      "transition_batches/tuned", "transition_batches/defaults",
                      "transition_batches_wal/tuned", "transition_batches_wal/tuned",
                      "transition_batches_wal/tuned", "sample_batches/tuned",
                      "sample_batches/defaults"}));
  EXPECT_EQ(logged, (std::vector<std::vector<int>>{{256, 29, 8}, {64, 29, 8}, {64, 2, 2}}));
}

TEST(BenchDdsCliTest, UnknownCaseIsAUsageError) {
  const CommandResult run = RunDfc("bench dds --cases latency,nope");
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

}  // namespace
