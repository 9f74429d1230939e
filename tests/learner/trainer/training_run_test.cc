// Tests learner/trainer/training_run.{h,cc} and train_eval.{h,cc}: the setup `dfc train` and the
// learner role share, and `dfc train`'s in-process evaluation. What it pins: a fresh run writes
// config.txt (the config as given, parsing back to it) and metrics.{csv,jsonl} and no eval log;
// the sampler starts from the seed it is given; a resumed run starts at the latest checkpoint's
// step, leaves config.txt alone, drops the log rows after that step (metrics and eval alike) and
// trains on bit for bit as the uninterrupted run did; init_from counts the checkpoint's step but
// starts the files afresh; the Trainer it makes allocates nothing per step; TrainEval evaluates
// on its due steps in real MuJoCo, logs the shared columns then eval_seconds, repeats itself at a
// step (its own seed stream) and touches neither the agent's nor the sampler's stream.
#include "learner/trainer/training_run.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "actor/envs/registry.h"
#include "common/checkpoint/checkpoint_io.h"
#include "common/log/csv_table.h"
#include "common/nn/isa.h"
#include "common/nn/matmul_precision.h"
#include "learner/checkpoint_numerics.h"
#include "learner/config.h"
#include "learner/o2o.h"
#include "learner/trainer/run_seeds.h"
#include "learner/trainer/table_batch_source.h"
#include "learner/trainer/train_eval.h"
#include "replay/table.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace dfc::learner {
namespace {

namespace fs = std::filesystem;
using dfc::testing::CsvHeader;
using dfc::testing::CsvRows;
using dfc::testing::ReadWholeFile;

constexpr char kEnv[] = "pointmaze-tworoute-v0";

// A small resolved FQL config: log every 5 steps, checkpoint every 10.
RunConfig SmallConfig() {
  RunConfig c = DefaultRunConfig();
  c.mutable_agent()->set_agent("fql");
  c.mutable_agent()->clear_hidden_dims();
  c.mutable_agent()->add_hidden_dims(32);
  c.mutable_agent()->add_hidden_dims(32);
  c.mutable_agent()->set_batch_size(16);
  c.mutable_agent()->set_flow_steps(3);
  c.set_seed(3);
  c.set_steps(20);
  c.set_log_every(5);
  c.set_checkpoint_every(10);
  c.set_eval_every(0);
  return ResolvedRunConfig(c, O2oPlan{.offline_steps = c.steps()});
}

// A table of random transitions with the env's dims (TrainEval checks them against the env's).
struct Data {
  explicit Data(int obs, int act) : table({.obs_dim = obs, .action_dim = act, .capacity = 256}) {
    Rng rng(11);
    for (int i = 0; i < 256; ++i) {
      std::vector<float> o(obs), a(act), n(obs);
      for (float& v : o) v = float(rng.Normal());
      for (float& v : a) v = float(rng.Uniform(-1, 1));
      for (float& v : n) v = float(rng.Normal());
      table.Append({.observations = o.data(),
                    .actions = a.data(),
                    .rewards = float(rng.Normal()),
                    .next_observations = n.data(),
                    .masks = 1.0f});
    }
  }
  replay::ReplayTable table;
};

struct Dims {
  int obs = 0, act = 0;
};
Dims EnvDims() {
  auto env = std::move(actor::MakeEnv(kEnv)).value();
  return {env->spec().obs_dim, env->spec().action_dim};
}

TrainingRunOptions Options(const RunConfig& c, const std::string& out, bool resume = false) {
  const Dims d = EnvDims();
  return {.config = c,
          .obs_dim = d.obs,
          .action_dim = d.act,
          .out = out,
          .resume = resume,
          .sampler_seed = TableSamplerSeed(c.seed())};
}

// Trains `run` to end_step on `data`; returns the Trainer's status.
Status Train(TrainingRun& run, Data& data, std::int64_t end_step, TrainerHooks hooks = {}) {
  TableBatchSource source(data.table, run.sampler());
  return run.MakeTrainer(source, end_step, std::move(hooks))->Run();
}

class TrainingRunTest : public ::testing::Test {
 protected:
  void SetUp() override { omp_set_num_threads(1); }
  dfc::testing::ScopedTempDir dir_;
  Data data_{EnvDims().obs, EnvDims().act};
};

TEST_F(TrainingRunTest, FreshRunWritesConfigAndMetricsButNoEvalLog) {
  const RunConfig c = SmallConfig();
  auto run = std::move(TrainingRun::Make(Options(c, dir_.path()))).value();
  EXPECT_EQ(run->start_step(), 0);
  EXPECT_EQ(run->start_checkpoint(), "");
  EXPECT_STREQ(run->agent().name(), "fql");
  // config.txt is the config as given, and parses back to it.
  const std::string text = ReadWholeFile(TrainingRun::ConfigPath(dir_.path()));
  auto parsed = ParseRunConfigText(text, "config.txt");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(ToText(*parsed), ToText(c));
  EXPECT_TRUE(fs::exists(fs::path(dir_.path()) / "metrics.csv"));
  EXPECT_TRUE(fs::exists(fs::path(dir_.path()) / "metrics.jsonl"));
  EXPECT_FALSE(fs::exists(fs::path(dir_.path()) / "eval.csv"));  // only on OpenEvalLog
  // The sampler is the stream of the seed given.
  Rng expected(TableSamplerSeed(c.seed()));
  EXPECT_EQ(run->sampler().Next(), expected.Next());
  // The eval log opens once; later calls give the same log (a reopen would truncate it).
  logging::MetricsLog* eval = std::move(run->OpenEvalLog()).value();
  ASSERT_TRUE(eval->Log(5, {{"success", 1.0}}).ok());
  EXPECT_EQ(std::move(run->OpenEvalLog()).value(), eval);
  EXPECT_EQ(CsvRows((fs::path(dir_.path()) / "eval.csv").string()), 1);
}

TEST_F(TrainingRunTest, TrainerFollowsTheConfigsSchedule) {
  auto run = std::move(TrainingRun::Make(Options(SmallConfig(), dir_.path()))).value();
  ASSERT_TRUE(Train(*run, data_, 20).ok());
  EXPECT_EQ(CsvRows((fs::path(dir_.path()) / "metrics.csv").string()), 4);  // 5, 10, 15, 20
  auto steps = checkpoint::ListCheckpoints(dir_.path());
  ASSERT_TRUE(steps.ok());
  EXPECT_EQ(steps->size(), 2u);  // 10, 20
  // Every checkpoint stores the config text.
  auto ckpt = checkpoint::ReadCheckpoint(dir_.path());
  ASSERT_TRUE(ckpt.ok());
  EXPECT_EQ(ckpt->step(), 20);
}

TEST_F(TrainingRunTest, ResumeStartsAtTheCheckpointDropsLaterRowsAndTrainsOnExactly) {
  // The uninterrupted run, for reference.
  dfc::testing::ScopedTempDir whole;
  {
    auto run = std::move(TrainingRun::Make(Options(SmallConfig(), whole.path()))).value();
    ASSERT_TRUE(Train(*run, data_, 20).ok());
  }
  // A run that died after logging step 15 (its checkpoint at 10 the last one on disk).
  {
    auto run = std::move(TrainingRun::Make(Options(SmallConfig(), dir_.path()))).value();
    logging::MetricsLog* eval = std::move(run->OpenEvalLog()).value();
    TrainerHooks hooks;
    hooks.after_step = [&](std::int64_t step, const MetricsRow&) -> Status {
      if (step % 5 == 0) return eval->Log(step, {{"success", 1.0}});
      return Status::Ok();
    };
    ASSERT_TRUE(Train(*run, data_, 20, std::move(hooks)).ok());
  }
  fs::remove(checkpoint::CheckpointPath(dir_.path(), 20));
  const std::string config_path = TrainingRun::ConfigPath(dir_.path());
  const std::string marked = ReadWholeFile(config_path) + "# kept\n";
  { std::ofstream(config_path) << marked; }

  auto run = std::move(TrainingRun::Make(Options(SmallConfig(), dir_.path(), true))).value();
  EXPECT_EQ(run->start_step(), 10);
  EXPECT_EQ(run->start_checkpoint(), checkpoint::CheckpointPath(dir_.path(), 10));
  EXPECT_EQ(ReadWholeFile(config_path), marked);  // a resumed run does not rewrite it
  const std::string metrics = (fs::path(dir_.path()) / "metrics.csv").string();
  const std::string eval_csv = (fs::path(dir_.path()) / "eval.csv").string();
  EXPECT_EQ(CsvRows(metrics), 2);   // 5, 10: the rows after the checkpoint are gone
  EXPECT_EQ(CsvRows(eval_csv), 4);  // not yet opened: untouched
  ASSERT_TRUE(run->OpenEvalLog().ok());
  EXPECT_EQ(CsvRows(eval_csv), 2);  // opened at the same offset
  ASSERT_TRUE(Train(*run, data_, 20).ok());
  EXPECT_EQ(CsvRows(metrics), 4);
  EXPECT_EQ(ReadWholeFile(checkpoint::CheckpointPath(dir_.path(), 20)),
            ReadWholeFile(checkpoint::CheckpointPath(whole.path(), 20)));
}

TEST_F(TrainingRunTest, InitFromCountsTheCheckpointsStepWithFreshFiles) {
  dfc::testing::ScopedTempDir first;
  {
    auto run = std::move(TrainingRun::Make(Options(SmallConfig(), first.path()))).value();
    ASSERT_TRUE(Train(*run, data_, 10).ok());
  }
  TrainingRunOptions o = Options(SmallConfig(), dir_.path());
  o.init_from = first.path();
  auto run = std::move(TrainingRun::Make(o)).value();
  EXPECT_EQ(run->start_step(), 10);
  EXPECT_EQ(run->start_checkpoint(), "");  // its own run directory has none yet
  EXPECT_TRUE(fs::exists(TrainingRun::ConfigPath(dir_.path())));
  // Fresh files (rows come with the first log), not the first run's.
  EXPECT_EQ(ReadWholeFile((fs::path(dir_.path()) / "metrics.csv").string()), "");

  o.init_from = (fs::path(first.path()) / "nothing-here").string();
  const auto missing = TrainingRun::Make(o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("--init-from"), std::string::npos)
      << missing.status().message();
}

// Checkpoints record the numerics that ran (precision requested and effective, kernel set); a
// resume or an init-from where another set would run warns naming both (it is not an error: the
// state restores exactly), one on the same set says nothing, and a checkpoint from before bf16
// (no fields) reads as fp32 on an unrecorded set.
TEST_F(TrainingRunTest, CheckpointsRecordTheirNumericsAndARestoreOnAnotherSetWarns) {
  if (!nn::CpuHasIsa(nn::KernelIsa::kAvx2)) GTEST_SKIP() << "needs two kernel sets";
  const nn::KernelIsa saved = nn::ActiveIsa();
  nn::SetActiveIsa(nn::KernelIsa::kAvx2);
  {
    auto run = std::move(TrainingRun::Make(Options(SmallConfig(), dir_.path()))).value();
    EXPECT_TRUE(run->notices().empty());  // fp32: no fallback to speak of
    ASSERT_TRUE(Train(*run, data_, 10).ok());
  }
  auto ckpt = checkpoint::ReadCheckpoint(dir_.path());
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  EXPECT_EQ(ckpt->matmul_precision_requested(), "fp32");
  EXPECT_EQ(ckpt->matmul_precision_effective(), "fp32");
  EXPECT_EQ(ckpt->kernel_set(), "avx2");
  {
    auto same = std::move(TrainingRun::Make(Options(SmallConfig(), dir_.path(), true))).value();
    EXPECT_TRUE(same->notices().empty());
  }
  nn::SetActiveIsa(nn::KernelIsa::kPortable);
  {
    auto other = std::move(TrainingRun::Make(Options(SmallConfig(), dir_.path(), true))).value();
    ASSERT_EQ(other->notices().size(), 1u);
    const std::string& w = other->notices()[0];
    EXPECT_NE(w.find("warning: --resume " + dir_.path()), std::string::npos) << w;
    EXPECT_NE(w.find("the checkpoint ran avx2 / fp32, this host runs portable / fp32"),
              std::string::npos)
        << w;
    dfc::testing::ScopedTempDir second;
    TrainingRunOptions o = Options(SmallConfig(), second.path());
    o.init_from = dir_.path();
    auto init = std::move(TrainingRun::Make(o)).value();
    ASSERT_EQ(init->notices().size(), 1u);
    EXPECT_NE(init->notices()[0].find("warning: --init-from " + dir_.path()), std::string::npos)
        << init->notices()[0];
  }
  nn::SetActiveIsa(saved);
  // Before bf16: no numerics recorded; it ran fp32, so an fp32 run here says nothing, and one
  // that will run bf16 (emulated) names the difference.
  checkpoint::Checkpoint old = *ckpt;
  old.clear_matmul_precision_requested();
  old.clear_matmul_precision_effective();
  old.clear_kernel_set();
  EXPECT_EQ(RecordedNumerics(old), "unrecorded set / fp32");
  EXPECT_FALSE(NumericsMismatch(old, nn::MatmulPrecision::kFp32, "--resume x").has_value());
  nn::SetBf16Emulation(true);
  const auto bf16 = NumericsMismatch(old, nn::MatmulPrecision::kBf16Inference, "--resume x");
  nn::SetBf16Emulation(false);
  ASSERT_TRUE(bf16.has_value());
  EXPECT_NE(bf16->find("the checkpoint ran unrecorded set / fp32, this host runs "),
            std::string::npos)
      << *bf16;
}

TEST_F(TrainingRunTest, ResumeWithoutACheckpointIsAnError) {
  const auto run = TrainingRun::Make(Options(SmallConfig(), dir_.path(), true));
  ASSERT_FALSE(run.ok());
}

// The fault picks dfc train's exit code: 2 for what the config or flags got wrong, 1 for files.
TEST_F(TrainingRunTest, SetupFaultSaysWhetherTheConfigOrTheFilesFailed) {
  SetupFault fault = SetupFault::kWorld;
  {
    auto run = TrainingRun::Make(Options(SmallConfig(), dir_.path()), &fault);
    ASSERT_TRUE(run.ok()) << run.status().message();
    EXPECT_EQ(fault, SetupFault::kNone);
    ASSERT_TRUE(Train(**run, data_, 10).ok());
  }
  TrainingRunOptions no_dims = Options(SmallConfig(), dir_.path());
  no_dims.obs_dim = 0;  // no agent can be made
  ASSERT_FALSE(TrainingRun::Make(no_dims, &fault).ok());
  EXPECT_EQ(fault, SetupFault::kConfig);

  dfc::testing::ScopedTempDir empty;
  ASSERT_FALSE(TrainingRun::Make(Options(SmallConfig(), empty.path(), true), &fault).ok());
  EXPECT_EQ(fault, SetupFault::kWorld);  // --resume with no checkpoint in the directory

  dfc::testing::ScopedTempDir other;
  TrainingRunOptions wider = Options(SmallConfig(), other.path());
  wider.config.mutable_agent()->clear_hidden_dims();
  wider.config.mutable_agent()->add_hidden_dims(24);  // not the checkpoint's network
  wider.init_from = dir_.path();
  const auto unfit = TrainingRun::Make(wider, &fault);
  ASSERT_FALSE(unfit.ok());
  EXPECT_NE(unfit.status().message().find("does not fit this run's agent"), std::string::npos)
      << unfit.status().message();
  EXPECT_EQ(fault, SetupFault::kConfig);

  wider.init_from = (std::filesystem::path(empty.path()) / "nothing-here").string();
  ASSERT_FALSE(TrainingRun::Make(wider, &fault).ok());
  EXPECT_EQ(fault, SetupFault::kWorld);  // no checkpoint to read
}

TEST_F(TrainingRunTest, ItsTrainerAllocatesNothingPerStep) {
  RunConfig c = SmallConfig();
  c.set_log_every(0);
  c.set_checkpoint_every(0);
  auto run = std::move(TrainingRun::Make(Options(c, dir_.path()))).value();
  std::optional<dfc::testing::ScopedAllocCounter> counting;
  std::int64_t allocations = -1;
  TrainerHooks hooks;
  hooks.after_step = [&](std::int64_t step, const MetricsRow&) -> Status {
    if (step == 3) counting.emplace();  // after the first steps' lazy set-up
    if (step == 13) {
      allocations = counting->count();
      counting.reset();
    }
    return Status::Ok();
  };
  ASSERT_TRUE(Train(*run, data_, 20, std::move(hooks)).ok());
  EXPECT_EQ(allocations, 0);
}

// The seeds' values are part of every result (checkpoints, eval.csv): pinned here so that a change
// shows up as a decision, not a side effect.
TEST(RunSeedsTest, KeepTheirValues) {
  EXPECT_EQ(TableSamplerSeed(3), 3u + 7919u);
  EXPECT_EQ(kRemoteSamplerSeed, 0u);
  EXPECT_EQ(TrainEvalSeed(3, 40), 3u * 1000003u + 17u + 40u);
  EXPECT_EQ(EvalRequestSeed(3, 41), 3u * 7919u + 41u);
}

// --- TrainEval -------------------------------------------------------------------------------

TEST_F(TrainingRunTest, TrainEvalEvaluatesOnItsStepsWithItsOwnSeeds) {
  RunConfig c = SmallConfig();
  c.set_env(kEnv);
  c.set_eval_every(5);
  c.set_eval_episodes(2);
  auto run = std::move(TrainingRun::Make(Options(c, dir_.path()))).value();
  auto eval = std::move(TrainEval::Make(*run)).value();
  EXPECT_TRUE(eval->Due(5, 20));
  EXPECT_FALSE(eval->Due(6, 20));
  EXPECT_TRUE(eval->Due(17, 17));  // the last step always

  const std::uint64_t agent_next = Rng(run->agent().rng()).Next();
  const std::uint64_t sampler_next = Rng(run->sampler()).Next();
  auto line = eval->Run(5);
  ASSERT_TRUE(line.ok()) << line.status().message();
  EXPECT_NE(line->find("eval step 5: success"), std::string::npos) << *line;
  EXPECT_NE(line->find("(2 eps)"), std::string::npos) << *line;
  // In the actors' precision, and it says so (fp32 here: the config's default).
  EXPECT_NE(line->find(", acting in " + nn::DescribePrecision(nn::MatmulPrecision::kFp32)),
            std::string::npos)
      << *line;
  ASSERT_TRUE(eval->Run(5).ok());
  // Evaluating draws from neither the agent's nor the sampler's stream.
  EXPECT_EQ(Rng(run->agent().rng()).Next(), agent_next);
  EXPECT_EQ(Rng(run->sampler()).Next(), sampler_next);

  const std::string csv = (fs::path(dir_.path()) / "eval.csv").string();
  EXPECT_EQ(CsvHeader(csv),
            "step,wall_s,success,success_std,return_mean,return_std,length_mean,episodes,"
            "eval_seconds");
  ASSERT_EQ(CsvRows(csv), 2);
  auto table = logging::ReadCsvTable(csv);
  ASSERT_TRUE(table.ok()) << table.status().message();
  const auto& returns = *table->Find("return_mean");
  EXPECT_EQ(returns[0], returns[1]);  // the same step evaluates the same episodes
  EXPECT_EQ((*table->Find("episodes"))[0], 2.0);
}

TEST_F(TrainingRunTest, TrainEvalWithNothingToEvaluateInWritesNoLog) {
  RunConfig c = SmallConfig();
  c.set_env(kEnv);
  c.set_eval_every(0);
  auto run = std::move(TrainingRun::Make(Options(c, dir_.path()))).value();
  auto off = std::move(TrainEval::Make(*run)).value();
  EXPECT_FALSE(off->Due(20, 20));

  RunConfig d4rl = SmallConfig();
  d4rl.set_env("hopper-medium-v2");  // a D4RL name dfc does not simulate
  d4rl.set_eval_every(5);
  auto run2 = std::move(TrainingRun::Make(Options(d4rl, dir_.path()))).value();
  auto none = std::move(TrainEval::Make(*run2)).value();
  EXPECT_FALSE(none->Due(5, 20));
  EXPECT_FALSE(fs::exists(fs::path(dir_.path()) / "eval.csv"));
}

TEST_F(TrainingRunTest, TrainEvalRefusesAnEnvWithOtherDims) {
  RunConfig c = SmallConfig();
  c.set_env(kEnv);
  c.set_eval_every(5);
  TrainingRunOptions o = Options(c, dir_.path());
  o.obs_dim += 1;
  auto run = std::move(TrainingRun::Make(o)).value();
  const auto eval = TrainEval::Make(*run);
  ASSERT_FALSE(eval.ok());
  EXPECT_NE(eval.status().message().find("does not match the dataset's dims"), std::string::npos);
}

}  // namespace
}  // namespace dfc::learner
