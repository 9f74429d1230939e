// Tests learner/trainer/trainer.{h,cc}: the training loop shared by `dfc train` and the learner
// role, driven by a fake BatchSource and a small real agent. What it pins: one source batch per
// step, the logging and checkpoint schedule, the final checkpoint on every way the loop ends,
// the stop hook, the NaN stop (error names the step and the last good checkpoint, nothing is
// written after it, and the agent is still the last good step's), and a resumed run that does not
// rewrite its own checkpoint.
#include "learner/trainer/trainer.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <limits>
#include <string>
#include <vector>

#include "common/checkpoint/checkpoint_io.h"
#include "tests/learner/agents/agent_testing.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace dfc::learner {
namespace {

// Random transitions; `end_after` calls then false (-1: never); a NaN reward on call `nan_at`.
class FakeSource final : public BatchSource {
 public:
  explicit FakeSource(int end_after = -1, int nan_at = -1)
      : end_after_(end_after), nan_at_(nan_at) {}
  StatusOr<bool> Next(Batch& batch) override {
    if (end_after_ >= 0 && calls_ >= end_after_) return false;
    ++calls_;
    Rng rng(static_cast<std::uint64_t>(calls_));
    const auto fill = [&](AlignedBuffer<float>& b, double lo, double hi) {
      for (std::size_t i = 0; i < b.size(); ++i) b[i] = float(rng.Uniform(lo, hi));
    };
    fill(batch.observations, -1, 1);
    fill(batch.next_observations, -1, 1);
    fill(batch.actions, -1, 1);
    fill(batch.rewards, -1, 0);
    for (std::size_t i = 0; i < batch.masks.size(); ++i) batch.masks[i] = 1;
    if (calls_ == nan_at_) batch.rewards[3] = std::numeric_limits<float>::quiet_NaN();
    return true;
  }
  int calls() const { return calls_; }

 private:
  int end_after_, nan_at_;
  int calls_ = 0;
};

using dfc::testing::CsvHeader;
using dfc::testing::CsvRows;

std::vector<std::int64_t> CheckpointSteps(const std::string& dir) {
  std::vector<std::int64_t> steps;
  auto all = checkpoint::ListCheckpoints(dir);
  if (!all.ok()) return steps;
  for (const auto& path : *all) {
    auto c = checkpoint::ReadCheckpoint(path);
    if (c.ok()) steps.push_back(c->step());
  }
  return steps;
}

struct Fixture {
  Fixture() {
    omp_set_num_threads(1);
    AgentOptions o = testing::Small("fql");
    o.batch_size = 16;
    agent = std::move(MakeAgent(o)).value();
    log = std::make_unique<logging::MetricsLog>(
        std::move(logging::MetricsLog::Open(dir.path(), "metrics", false)).value());
  }
  TrainerOptions Options(std::int64_t end, int log_every, int checkpoint_every) const {
    return {.end_step = end,
            .log_every = log_every,
            .checkpoint_every = checkpoint_every,
            .out = dir.path(),
            .config_text = "agent { agent: \"fql\" }"};
  }
  dfc::testing::ScopedTempDir dir;
  std::unique_ptr<Agent> agent;
  Rng sampler{11};
  std::unique_ptr<logging::MetricsLog> log;
};

TEST(TrainerTest, OneBatchPerStepLogsAndCheckpointsOnSchedule) {
  Fixture f;
  FakeSource source;
  std::vector<std::int64_t> after;
  TrainerHooks hooks;
  hooks.after_step = [&](std::int64_t step, const MetricsRow&) {
    after.push_back(step);
    return Status::Ok();
  };
  hooks.log_columns = [](std::int64_t step, MetricsRow& row) {
    row.emplace_back("role_column", static_cast<double>(step));
  };
  Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(25, 10, 10), hooks);
  ASSERT_TRUE(t.Run().ok());
  EXPECT_EQ(t.step(), 25);
  EXPECT_EQ(source.calls(), 25);
  ASSERT_EQ(after.size(), 25u);
  EXPECT_EQ(after.front(), 1);
  EXPECT_EQ(after.back(), 25);
  // Rows at 10, 20 and the end (25); the role's column after steps_per_s.
  EXPECT_EQ(CsvRows(f.log->csv_path()), 3);
  const std::string header = CsvHeader(f.log->csv_path());
  EXPECT_NE(header.find("steps_per_s,role_column"), std::string::npos) << header;
  // Checkpoints at 10, 20 and the final one at 25.
  EXPECT_EQ(CheckpointSteps(f.dir.path()), (std::vector<std::int64_t>{10, 20, 25}));
  EXPECT_EQ(t.last_checkpoint(), checkpoint::CheckpointPath(f.dir.path(), 25));
}

TEST(TrainerTest, FinalCheckpointIsNotWrittenTwice) {
  Fixture f;
  FakeSource source;
  Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(20, 0, 10));
  ASSERT_TRUE(t.Run().ok());
  EXPECT_EQ(CheckpointSteps(f.dir.path()), (std::vector<std::int64_t>{10, 20}));
  EXPECT_EQ(CsvRows(f.log->csv_path()), 1);  // log_every 0: the end only
}

TEST(TrainerTest, StopHookEndsTheLoopWithAFinalCheckpoint) {
  Fixture f;
  FakeSource source;
  int asked = 0;
  TrainerHooks hooks;
  hooks.stop = [&] { return ++asked > 7; };
  Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(100, 5, 0), hooks);
  ASSERT_TRUE(t.Run().ok());
  EXPECT_EQ(t.step(), 7);
  EXPECT_EQ(source.calls(), 7);
  EXPECT_EQ(CheckpointSteps(f.dir.path()), (std::vector<std::int64_t>{7}));
}

TEST(TrainerTest, SourceThatEndsEndsTheLoop) {
  Fixture f;
  FakeSource source(/*end_after=*/4);
  Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(100, 0, 0));
  ASSERT_TRUE(t.Run().ok());
  EXPECT_EQ(t.step(), 4);
  EXPECT_EQ(CheckpointSteps(f.dir.path()), (std::vector<std::int64_t>{4}));
}

TEST(TrainerTest, NonFiniteLossStopsNamingTheStepAndTheLastGoodCheckpoint) {
  Fixture f;
  FakeSource source(-1, /*nan_at=*/13);
  int after = 0;
  TrainerHooks hooks;
  hooks.after_step = [&](std::int64_t, const MetricsRow&) {
    ++after;
    return Status::Ok();
  };
  Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(100, 0, 5), hooks);
  const Status s = t.Run();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("step 13"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(checkpoint::CheckpointPath(f.dir.path(), 10)), std::string::npos)
      << s.message();
  EXPECT_EQ(t.step(), 12);
  EXPECT_EQ(after, 12);
  // No checkpoint of the failed step: the last one stays the good step 10.
  EXPECT_EQ(CheckpointSteps(f.dir.path()), (std::vector<std::int64_t>{5, 10}));
}

// The failed step changed nothing (Agent::TrainStep's contract): a checkpoint written after the
// NaN stop is byte for byte the one a run that simply ended at the last good step writes (agent
// state, counters, both random streams).
TEST(TrainerTest, ACheckpointAfterTheNanStopIsTheLastGoodStep) {
  Fixture failed, ended;
  FakeSource nan_source(-1, /*nan_at=*/8), plain_source;
  Trainer t(*failed.agent, failed.sampler, nan_source, *failed.log, failed.Options(100, 0, 0));
  const Status s = t.Run();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("the step was undone"), std::string::npos) << s.message();
  ASSERT_EQ(t.step(), 7);
  ASSERT_TRUE(t.Checkpoint().ok());
  Trainer u(*ended.agent, ended.sampler, plain_source, *ended.log, ended.Options(7, 0, 0));
  ASSERT_TRUE(u.Run().ok());
  const std::string a =
      dfc::testing::ReadWholeFile(checkpoint::CheckpointPath(failed.dir.path(), 7));
  const std::string b =
      dfc::testing::ReadWholeFile(checkpoint::CheckpointPath(ended.dir.path(), 7));
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "the checkpoint after the failed step differs from the last good step's";
}

TEST(TrainerTest, AfterStepErrorEndsTheRunWithoutAFinalCheckpoint) {
  Fixture f;
  FakeSource source;
  TrainerHooks hooks;
  hooks.after_step = [](std::int64_t step, const MetricsRow&) {
    return step == 3 ? Status::Error("disk full") : Status::Ok();
  };
  Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(100, 0, 0), hooks);
  const Status s = t.Run();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "disk full");
  EXPECT_TRUE(CheckpointSteps(f.dir.path()).empty());
}

TEST(TrainerTest, ResumedRunAtItsEndTrainsNothingAndKeepsItsCheckpoint) {
  Fixture f;
  {
    FakeSource source;
    Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(6, 0, 0));
    ASSERT_TRUE(t.Run().ok());
  }
  const std::string path = checkpoint::CheckpointPath(f.dir.path(), 6);
  std::error_code ec;
  const auto written = std::filesystem::last_write_time(path, ec);
  ASSERT_FALSE(ec);
  FakeSource source;
  Trainer t(*f.agent, f.sampler, source, *f.log, f.Options(6, 0, 0));
  t.StartAt(6, path);
  ASSERT_TRUE(t.Run().ok());
  EXPECT_EQ(source.calls(), 0);
  EXPECT_EQ(t.last_checkpoint(), path);
  EXPECT_EQ(std::filesystem::last_write_time(path), written);
}

}  // namespace
}  // namespace dfc::learner
