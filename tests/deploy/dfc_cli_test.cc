// The dfc binary as a user runs it: --help on every command, exit codes, `dfc bench nn --json`
// and `dfc bench replay --json` printing one well-formed object per line with the documented
// fields, and `dfc dataset info / convert` on real files.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "common/nn/isa.h"
#include "common/plot/color.h"
#include "common/plot/image.h"
#include "common/rng.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"

namespace {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// env: assignments put before the binary, e.g. "DFC_KERNELS=portable".
CommandResult RunDfc(const std::string& args, const std::string& env = "") {
  CommandResult run;
  const std::string command =
      (env.empty() ? "" : "env " + env + " ") + std::string(DFC_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.output.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

TEST(DfcCliTest, HelpOnEveryCommand) {
  for (const char* args :
       {"--help", "bench --help", "bench nn --help", "bench replay --help", "bench step --help",
        "dataset --help", "dataset info --help", "dataset convert --help", "selftest --help",
        "selftest kernels --help"}) {
    const CommandResult run = RunDfc(args);
    EXPECT_EQ(run.exit_code, 0) << args << "\n" << run.output;
    EXPECT_NE(run.output.find("Usage: dfc"), std::string::npos) << args;
  }
  EXPECT_NE(RunDfc("--help").output.find("bench"), std::string::npos);
  EXPECT_NE(RunDfc("bench nn --help").output.find("--json"), std::string::npos);
}

TEST(DfcCliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(RunDfc("").exit_code, 2);
  EXPECT_EQ(RunDfc("no-such-command").exit_code, 2);
  EXPECT_EQ(RunDfc("bench nn --threads 0").exit_code, 2);
  EXPECT_EQ(RunDfc("bench nn --no-such-flag").exit_code, 2);
}

// DFC_KERNELS naming no set is refused before any command runs, with the values that work.
// (A set the CPU lacks is refused the same way: IsaTest covers that message for every CPU.)
TEST(DfcCliTest, AnUnknownKernelSetExitsWithTwoAndNamesTheChoices) {
  const CommandResult run = RunDfc("bench nn --help", "DFC_KERNELS=avx9");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("DFC_KERNELS=avx9 is not a kernel set"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("auto, avx512_bf16, avx512, avx2 or portable"), std::string::npos)
      << run.output;
  EXPECT_EQ(RunDfc("bench nn --help", "DFC_KERNELS=portable").exit_code, 0);
}

// `dfc selftest kernels` names the set it runs and how it was chosen, and passes on it (the
// emulated CPUs' runs are tests/deploy/qemu_kernels_test.sh).
TEST(DfcCliTest, SelftestKernelsNamesTheForcedSetAndPasses) {
  const CommandResult run = RunDfc("selftest kernels", "DFC_KERNELS=portable");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("kernel set portable (DFC_KERNELS=portable; this CPU's widest is "),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("GEMM kernel portable 5x8"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("all 12 checks passed on kernel set portable"), std::string::npos)
      << run.output;
  EXPECT_EQ(run.output.find("FAILED"), std::string::npos) << run.output;
}

TEST(DfcCliTest, BenchNnJsonHasOneObjectPerLineWithDocumentedFields) {
  const CommandResult run =
      RunDfc("bench nn --json --threads 1 --rows 64,100 --repetitions 1 --min-seconds 0");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // The set the child picks (this process reads the same DFC_KERNELS): bf16 rows only on a bf16
  // set.
  const bool bf16 = dfc::nn::IsaHasBf16(dfc::nn::ActiveIsa());
  std::istringstream lines(run.output);
  std::string line;
  std::set<std::string> cases;
  std::set<int> rows;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);  // throws (fails the test) on a malformed line
    const std::string name = j.at("case");
    cases.insert(name);
    EXPECT_EQ(j.at("threads").get<int>(), 1) << line;
    if (name == "bf16_peak") {
      // Measured where auto picks a set with bf16 dot products; otherwise says so.
      EXPECT_EQ(j.at("available").get<bool>(), bf16) << line;
      if (bf16) {
        EXPECT_GT(j.at("gflops").get<double>(), 0.0) << line;
      }
      continue;
    }
    EXPECT_GT(j.at("gflops").get<double>(), 0.0) << line;
    if (name == "fma_peak") continue;
    EXPECT_GT(j.at("seconds").get<double>(), 0.0) << line;
    rows.insert(j.at("rows").get<int>());
  }
  std::set<std::string> want = {"fma_peak", "bf16_peak",   "gemm_512",      "gemm_512_eigen",
                                "mlp_fwd",  "mlp_fwd_bwd", "actor_fwd_1row"};
  if (bf16) want.insert({"gemm_512_bf16", "mlp_fwd_bf16"});
  EXPECT_EQ(cases, want);
  EXPECT_EQ(rows, (std::set<int>{1, 64, 100}));
}

dfc::replay::Dataset TwoEpisodes() {
  dfc::replay::Dataset d;
  d.source = "cli";
  d.format = "npz";
  d.obs_dim = 2;
  d.action_dim = 2;
  for (int i = 0; i < 10; ++i) {
    d.observations.insert(d.observations.end(), {float(i), 0.0f});
    d.next_observations.insert(d.next_observations.end(), {float(i + 1), 0.0f});
    d.actions.insert(d.actions.end(), {0.1f, -0.1f});
    d.rewards.push_back(i == 4 ? 0.0f : -1.0f);
    d.masks.push_back(i == 4 ? 0.0f : 1.0f);
    d.terminals.push_back(i == 4 || i == 9 ? 1.0f : 0.0f);
  }
  return d;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) /
          ("dfc_cli_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// An OGBench-layout file with no rewards, whose env nothing names: info shows its structure and
// says what it could not compute and why, instead of only refusing.
TEST(DfcCliTest, DatasetInfoShowsTheStructureOfAFileItCannotLabel) {
  dfc::replay::OgbenchEpisodes raw;
  raw.obs_dim = raw.action_dim = raw.qpos_dim = raw.qvel_dim = 2;
  const float row[2] = {0.5f, -0.5f};
  for (int i = 0; i < 7; ++i) raw.Append(row, row, row, row, i == 2 || i == 6);
  const std::string path = TempPath("unlabelled_collection.npz");
  ASSERT_TRUE(dfc::replay::SaveOgbenchNpz(path, raw).ok());
  const CommandResult json = RunDfc("dataset info " + path + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const auto j = nlohmann::json::parse(json.output);
  EXPECT_TRUE(j.at("structure_only").get<bool>());
  EXPECT_EQ(j.at("rows"), 7);
  EXPECT_EQ(j.at("episodes"), 2);
  EXPECT_EQ(j.at("obs_dim"), 2);
  EXPECT_EQ(j.at("action_dim"), 2);
  EXPECT_EQ(j.at("keys").at("terminals").at("dtype"), "|b1");
  EXPECT_NE(j.at("reason").get<std::string>().find("--env"), std::string::npos);
  EXPECT_EQ(j.at("not_computed").size(), 4u);
  const CommandResult text = RunDfc("dataset info " + path);
  EXPECT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("not computed  rewards"), std::string::npos) << text.output;
  // With the env it loads as a dataset again.
  EXPECT_EQ(RunDfc("dataset info " + path + " --env pointmaze-medium-navigate-v0").exit_code, 0);
}

TEST(DfcCliTest, DatasetInfoJsonAndConvertRoundTrip) {
  const std::string npz = TempPath("two.npz"), hdf5 = TempPath("two.hdf5");
  ASSERT_TRUE(dfc::replay::SaveDataset(TwoEpisodes(), npz).ok());
  const CommandResult info = RunDfc("dataset info " + npz + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const auto j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j.at("format"), "npz");
  EXPECT_EQ(j.at("transitions"), 10);
  EXPECT_EQ(j.at("episodes"), 2);
  EXPECT_EQ(j.at("obs_dim"), 2);
  EXPECT_EQ(j.at("action_dim"), 2);
  EXPECT_DOUBLE_EQ(j.at("success_fraction").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j.at("return").at("mean").get<double>(), -4.5);  // episodes of -4 and -5

  const CommandResult convert = RunDfc("dataset convert " + npz + " --to " + hdf5);
  ASSERT_EQ(convert.exit_code, 0) << convert.output;
  const CommandResult info2 = RunDfc("dataset info " + hdf5 + " --json");
  ASSERT_EQ(info2.exit_code, 0) << info2.output;
  const auto j2 = nlohmann::json::parse(info2.output);
  EXPECT_EQ(j2.at("format"), "hdf5");
  EXPECT_EQ(j2.at("transitions"), 10);
  EXPECT_EQ(j2.at("return"), j.at("return"));
  EXPECT_EQ(RunDfc("dataset info " + npz).exit_code, 0);  // the human-readable table
}

TEST(DfcCliTest, DatasetCommandsRefuseBadInputWithExitCodeOneAndTheFileName) {
  const std::string garbage = TempPath("garbage.npz");
  std::ofstream(garbage) << "not a dataset";
  const CommandResult bad = RunDfc("dataset info " + garbage);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find(garbage), std::string::npos) << bad.output;
  const std::string npz = TempPath("for_env.npz");
  ASSERT_TRUE(dfc::replay::SaveDataset(TwoEpisodes(), npz).ok());
  const CommandResult env = RunDfc("dataset info " + npz + " --env antmaze-large-play-v2");
  EXPECT_EQ(env.exit_code, 1);
  EXPECT_NE(env.output.find("antmaze-large-play-v2"), std::string::npos) << env.output;
  EXPECT_NE(env.output.find(npz), std::string::npos) << env.output;
  const CommandResult convert = RunDfc("dataset convert " + npz + " --to " + TempPath("x.csv"));
  EXPECT_EQ(convert.exit_code, 1);
  EXPECT_EQ(RunDfc("dataset info").exit_code, 2);  // missing FILE: a usage error
}

TEST(DfcCliTest, BenchReplayJsonReportsSamplingAndSnapshotRates) {
  const CommandResult run =
      RunDfc("bench replay --json --rows 20000 --seconds 0.05 --repetitions 1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::istringstream lines(run.output);
  std::string line;
  std::set<std::string> cases;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    cases.insert(j.at("case").get<std::string>());
    if (j.contains("mb_per_s")) {
      EXPECT_GT(j.at("mb_per_s").get<double>(), 0.0) << line;
    }
    if (j.contains("batches_per_s")) {
      EXPECT_GT(j.at("batches_per_s").get<double>(), 0.0) << line;
    }
    // The write-ahead log's cases: each beside the log-off case of its dims.
    if (j.at("case").get<std::string>().rfind("ingest_", 0) == 0) {
      EXPECT_GT(j.at("vs_log_off").get<double>(), 0.0) << line;
      if (j.contains("sync_every_ms")) {
        EXPECT_GE(j.at("fsyncs_per_s").get<double>(), 0.0) << line;
        EXPECT_GT(j.at("log_mb_per_s").get<double>(), 0.0) << line;
      }
    }
  }
  EXPECT_EQ(cases, (std::set<std::string>{
                       "sample", "sample_while_appending", "snapshot_write", "snapshot_read",
                       "memcpy_baseline", "ingest_log_off", "ingest_log_default",
                       "ingest_log_default_inline_fsync", "ingest_log_default_encoded",
                       "ingest_log_default_writev_per_record", "ingest_log_every_record",
                       "ingest_log_every_5ms", "ingest_log_every_20ms", "ingest_log_every_100ms"}));
}

TEST(DfcCliTest, BenchStepJsonReportsTimeAndFlopsPerStep) {
  for (const char* agent : {"fql", "dfc"}) {
    const CommandResult run =
        RunDfc(std::string("bench step --json --threads 1 --steps 1 --agent ") + agent +
               " --preset cpu-small --set hidden_dims=32,32"
               " --set num_return_samples=5 --set flow_steps=2");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const auto j = nlohmann::json::parse(run.output.substr(run.output.find('{')));
    EXPECT_EQ(j.at("agent"), agent);
    EXPECT_GT(j.at("seconds_per_step").get<double>(), 0.0);
    EXPECT_GT(j.at("gflop_per_step").get<double>(), 0.0);
    EXPECT_GT(j.at("gflops").get<double>(), 0.0);
  }
  EXPECT_EQ(RunDfc("bench step --set no_such_field=1").exit_code, 2);
}

// A small generic dataset for training runs: 200 transitions of a 2-D task.
std::string TrainingData() {
  dfc::replay::Dataset d;
  d.source = "train";
  d.format = "npz";
  d.obs_dim = 2;
  d.action_dim = 2;
  dfc::Rng rng(4);
  for (int i = 0; i < 200; ++i) {
    const float x = float(rng.Uniform(-1, 1)), y = float(rng.Uniform(-1, 1));
    d.observations.insert(d.observations.end(), {x, y});
    d.actions.insert(d.actions.end(), {-x, -y});
    d.next_observations.insert(d.next_observations.end(), {0.8f * x, 0.8f * y});
    d.rewards.push_back(-std::sqrt(x * x + y * y));
    d.masks.push_back(1.0f);
    d.terminals.push_back(i % 50 == 49 ? 1.0f : 0.0f);
  }
  const std::string path = TempPath("train.npz");
  EXPECT_TRUE(dfc::replay::SaveDataset(d, path).ok());
  return path;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(DfcCliTest, TrainWritesMetricsAndCheckpointsAndResumesExactly) {
  const std::string data = TrainingData();
  const std::string small =
      " --set hidden_dims=16,16 --set num_return_samples=4 --set flow_steps=2"
      " --set batch_size=16 --set log_every=5 --set checkpoint_every=10";
  for (const char* agent : {"fql", "dfc"}) {
    const std::string straight = TempPath(std::string("straight_") + agent);
    const std::string resumed = TempPath(std::string("resumed_") + agent);
    std::filesystem::remove_all(straight);
    std::filesystem::remove_all(resumed);
    const std::string base = std::string("train --agent ") + agent + " --dataset " + data + small;
    const CommandResult a = RunDfc(base + " --steps 20 --out " + straight);
    ASSERT_EQ(a.exit_code, 0) << a.output;
    const CommandResult b = RunDfc(base + " --steps 10 --out " + resumed);
    ASSERT_EQ(b.exit_code, 0) << b.output;
    const CommandResult c = RunDfc("train --resume --steps 20 --out " + resumed);
    ASSERT_EQ(c.exit_code, 0) << c.output;
    // The resumed run is the same run: identical final checkpoint and metrics rows.
    const std::string ckpt = "/checkpoints/ckpt-0000000020.pb";
    EXPECT_EQ(ReadFile(straight + ckpt), ReadFile(resumed + ckpt)) << agent;
    const std::string csv = ReadFile(straight + "/metrics.csv");
    EXPECT_NE(csv.find("\n20,"), std::string::npos) << csv;
    // Rows without the two timing columns (wall_s second, steps_per_s last).
    const auto after_wall = [](const std::string& text) {
      std::string out;
      std::istringstream lines(text);
      std::string line;
      while (std::getline(lines, line)) {
        const auto first = line.find(','), second = line.find(',', first + 1);
        out += line.substr(0, first) + line.substr(second, line.rfind(',') - second) + "\n";
      }
      return out;
    };
    EXPECT_EQ(after_wall(csv), after_wall(ReadFile(resumed + "/metrics.csv"))) << agent;
    const std::string config = ReadFile(straight + "/config.txt");
    EXPECT_NE(config.find("agent: \"" + std::string(agent)), std::string::npos);
    // The effective values, not -1: FQL's collection noise 0, DFC's 0.3; offline data, warmup 1.
    EXPECT_NE(config.find(std::string("exploration_noise: ") +
                          (std::string(agent) == "fql" ? "0\n" : "0.3\n")),
              std::string::npos)
        << config;
    EXPECT_NE(config.find("online_warmup: 1\n"), std::string::npos) << config;
  }
}

// How often `needle` occurs in `text`.
int Occurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// bf16_inference on a kernel set without bf16 dot products (DFC_KERNELS=avx2 forced on any x86
// CPU): the run trains in fp32, says so once with the set and the fix, and config.txt records
// what ran; an fp32 run says nothing of the kind.
TEST(DfcCliTest, Bf16InferenceOnASetWithoutBf16RunsFp32AndSaysSoOnce) {
  const std::string data = TrainingData();
  const std::string base = "train --agent dfc --dataset " + data +
                           " --set hidden_dims=16,16 --set num_return_samples=4 --set flow_steps=2"
                           " --set batch_size=16 --steps 3 --out ";
  const std::string out = TempPath("bf16_fallback");
  std::filesystem::remove_all(out);
  const CommandResult run =
      RunDfc(base + out + " --set matmul_precision=bf16_inference", "DFC_KERNELS=avx2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Occurrences(run.output,
                        "bf16_inference requested, but the kernel set avx2 has no "
                        "bf16 dot products: the gradient-free passes run fp32 (run "
                        "on a CPU with AVX512_BF16, or unset DFC_KERNELS (now avx2))"),
            1)
      << run.output;
  EXPECT_NE(run.output.find("train: matmul avx2 / fp32 (bf16_inference requested;"),
            std::string::npos)
      << run.output;
  EXPECT_NE(ReadFile(out + "/config.txt").find("# matmul: avx2 / fp32 (bf16_inference requested;"),
            std::string::npos);
  const std::string fp32 = TempPath("bf16_fallback_fp32");
  std::filesystem::remove_all(fp32);
  const CommandResult plain = RunDfc(base + fp32, "DFC_KERNELS=avx2");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(Occurrences(plain.output, "requested, but the kernel set"), 0) << plain.output;
  EXPECT_NE(plain.output.find("train: matmul avx2 / fp32\n"), std::string::npos) << plain.output;
}

// `taskset -c N dfc train ...`: the process may run on one core, so it takes one OpenMP thread
// and says why; an explicit threads=N still wins. The child inherits this thread's mask.
TEST(DfcCliTest, TrainTakesOneThreadPerUsableCoreUnlessTold) {
  const std::string data = TrainingData();
  const std::string base = "train --agent fql --dataset " + data +
                           " --set hidden_dims=16,16 --set batch_size=16 --steps 2 --out ";
  const char* omp = std::getenv("OMP_NUM_THREADS");
  const std::string saved_omp = omp != nullptr ? omp : "";
  unsetenv("OMP_NUM_THREADS");
  for (const char* d : {"threads_pinned", "threads_told", "threads_all"})
    std::filesystem::remove_all(TempPath(d));
  cpu_set_t saved;
  ASSERT_EQ(sched_getaffinity(0, sizeof(saved), &saved), 0);
  int first = 0;
  while (!CPU_ISSET(first, &saved)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
  const CommandResult pinned = RunDfc(base + TempPath("threads_pinned"));
  const CommandResult told = RunDfc(base + TempPath("threads_told") + " --set threads=2");
  sched_setaffinity(0, sizeof(saved), &saved);
  const CommandResult all = RunDfc(base + TempPath("threads_all"));
  if (omp != nullptr) setenv("OMP_NUM_THREADS", saved_omp.c_str(), 1);

  ASSERT_EQ(pinned.exit_code, 0) << pinned.output;
  EXPECT_NE(pinned.output.find("train: 1 OpenMP thread (1 usable core, 0 actors on this host"),
            std::string::npos)
      << pinned.output;
  ASSERT_EQ(told.exit_code, 0) << told.output;
  EXPECT_NE(told.output.find("train: 2 OpenMP threads (set by threads=2; 1 usable core, so "
                             "threads will share cores)"),
            std::string::npos)
      << told.output;
  ASSERT_EQ(all.exit_code, 0) << all.output;
  const int cores = CPU_COUNT(&saved);
  const std::string expected = "train: " + std::to_string(cores) + " OpenMP thread" +
                               (cores == 1 ? "" : "s") + " (" + std::to_string(cores) +
                               " usable core";
  EXPECT_NE(all.output.find(expected), std::string::npos) << all.output;
}

TEST(DfcCliTest, InspectPrintsEachCriticsReturnDistribution) {
  const std::string data = TrainingData();
  for (const char* agent : {"fql", "dfc"}) {
    const std::string out = TempPath(std::string("inspect_") + agent);
    std::filesystem::remove_all(out);
    const CommandResult train =
        RunDfc(std::string("train --agent ") + agent + " --dataset " + data +
               " --set hidden_dims=16 --set num_return_samples=6"
               " --set flow_steps=2 --set batch_size=16 --steps 5 --out " +
               out);
    ASSERT_EQ(train.exit_code, 0) << train.output;
    const CommandResult run =
        RunDfc("inspect --checkpoint " + out + " --obs 0.5,-0.5 --action 0.1,0.2 --json");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const auto j = nlohmann::json::parse(run.output);
    ASSERT_TRUE(j.contains("main"));
    EXPECT_TRUE(j["main"].contains("mean"));
    if (std::string(agent) == "fql") {
      EXPECT_FALSE(j["main"].contains("quantiles"));
      EXPECT_FALSE(j.contains("flow"));
    } else {
      for (const char* critic : {"main", "flow"}) {
        const auto q = j[critic]["quantiles"].get<std::vector<double>>();
        ASSERT_EQ(q.size(), 6u) << critic;
        EXPECT_TRUE(std::is_sorted(q.begin(), q.end())) << critic;
        EXPECT_GE(j[critic]["std"].get<double>(), 0.0);
      }
    }
    EXPECT_EQ(RunDfc("inspect --checkpoint " + out + " --obs 1,2,3 --action 0,0").exit_code, 2);
    if (std::string(agent) == "fql") continue;
    // Against a known law (--truth): pooled calls, W1 to it and to its Huber quantiles, a figure.
    const std::string truth = out + "/truth.txt", figure = out + "/returns.png";
    std::ofstream(truth) << "-1\n1\n-1 1\n";
    const CommandResult read = RunDfc("inspect --checkpoint " + out +
                                      " --obs 0.5,-0.5 --action 0.1,0.2 --calls 4 --truth " +
                                      truth + " --kappa 1 --plot " + figure + " --json");
    ASSERT_EQ(read.exit_code, 0) << read.output;
    const auto t = nlohmann::json::parse(read.output);
    EXPECT_EQ(t["main"]["quantiles"].size(), 24u);  // 4 calls x M 6
    EXPECT_EQ(t["flow"]["quantiles"].size(), 24u);
    EXPECT_EQ(t["truth"]["samples"].get<int>(), 4);
    EXPECT_DOUBLE_EQ(t["truth"]["mean"].get<double>(), 0.0);
    EXPECT_EQ(t["truth"]["quantiles"].get<std::vector<double>>(),
              (std::vector<double>{-1, -1, -1, 1, 1, 1}));
    EXPECT_EQ(t["huber_quantiles"]["quantiles"].size(), 6u);
    for (const char* w : {"main_to_truth", "flow_to_truth", "main_to_huber_quantiles",
                          "huber_quantiles_to_truth"}) {
      EXPECT_GE(t["w1"][w].get<double>(), 0.0) << w;
    }
    EXPECT_GT(std::filesystem::file_size(figure), 1000u);
    // A figure needs a truth; a bad truth file and a run without an env are refused, with fixes.
    const CommandResult no_truth =
        RunDfc("inspect --checkpoint " + out + " --obs 0.5,-0.5 --action 0,0 --plot " + figure);
    EXPECT_EQ(no_truth.exit_code, 2);
    EXPECT_NE(no_truth.output.find("--rollouts N"), std::string::npos) << no_truth.output;
    std::ofstream(truth) << "-1\nnan\n";
    const CommandResult bad =
        RunDfc("inspect --checkpoint " + out + " --obs 0.5,-0.5 --action 0,0 --truth " + truth);
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.output.find("'nan' is not a finite number"), std::string::npos) << bad.output;
    const CommandResult no_env =
        RunDfc("inspect --checkpoint " + out + " --obs 0.5,-0.5 --action 0,0 --rollouts 5");
    EXPECT_EQ(no_env.exit_code, 2);
    EXPECT_NE(no_env.output.find("names no env"), std::string::npos) << no_env.output;
  }
  EXPECT_EQ(RunDfc("inspect --checkpoint " + TempPath("no_run") + " --obs 1 --action 1").exit_code,
            1);
}

TEST(DfcCliTest, TrainStopsOnANonFiniteLossNamingItAndTheStep) {
  const std::string out = TempPath("nan_run");
  std::filesystem::remove_all(out);
  const CommandResult run = RunDfc("train --agent fql --dataset " + TrainingData() +
                                   " --set hidden_dims=16 --set batch_size=16 --set critic_lr=1e30"
                                   " --steps 50 --out " +
                                   out);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("non-finite critic_loss"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("step "), std::string::npos) << run.output;
  EXPECT_EQ(RunDfc("train --agent fql --out " + out + "_x").exit_code, 2);  // no dataset
}

// --- dfc plot ---

bool StartsWithPngSignature(const std::string& path) {
  return ReadFile(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0;
}

TEST(DfcCliTest, PlotHelpOnEveryCommand) {
  for (const char* args : {"plot --help", "plot trajectories --help", "plot curves --help"}) {
    const CommandResult run = RunDfc(args);
    EXPECT_EQ(run.exit_code, 0) << args << "\n" << run.output;
    EXPECT_NE(run.output.find("Usage: dfc"), std::string::npos) << args;
  }
  const std::string plot = RunDfc("plot --help").output;
  EXPECT_NE(plot.find("trajectories"), std::string::npos) << plot;
  EXPECT_NE(plot.find("curves"), std::string::npos) << plot;
  EXPECT_NE(RunDfc("plot trajectories --help").output.find("--episodes"), std::string::npos);
  EXPECT_NE(RunDfc("plot curves --help").output.find("--online-start"), std::string::npos);
  EXPECT_EQ(RunDfc("plot").exit_code, 2);  // a subcommand is required
}

TEST(DfcCliTest, PlotTrajectoriesDrawsAGeneratedDatasetAsPngOrSvg) {
  const std::string data = TempPath("plot_tworoute.npz");
  const CommandResult gen =
      RunDfc("dataset generate --env pointmaze-tworoute-v0 --episodes 4 --out " + data);
  ASSERT_EQ(gen.exit_code, 0) << gen.output;
  // The file's name names no env, but the file stores it: info relabels without --env.
  const CommandResult info = RunDfc("dataset info " + data + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.output)["transitions"].get<int>(), 4 * 400) << info.output;

  const std::string png = TempPath("plot_t.png");
  std::filesystem::remove(png);
  const CommandResult run =
      RunDfc("plot trajectories " + data + " --env pointmaze-tworoute-v0 --out " + png);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(StartsWithPngSignature(png));
  EXPECT_NE(run.output.find(png), std::string::npos) << run.output;

  const std::string svg = TempPath("plot_t.svg");
  ASSERT_EQ(RunDfc("plot trajectories " + data + " --env pointmaze-tworoute-v0 --episodes 2 " +
                   "--out " + svg)
                .exit_code,
            0);
  const std::string doc = ReadFile(svg);
  EXPECT_NE(doc.find("<svg"), std::string::npos);
  // The first episode's path, stroked in palette colour 0 (31, 119, 180) as cairo writes it.
  EXPECT_NE(doc.find("stroke:rgb(12.156863%,46.666667%,70.588235%)"), std::string::npos);
  EXPECT_TRUE(doc.ends_with("</svg>\n"));

  const std::string pdf = TempPath("plot_t.pdf");
  ASSERT_EQ(
      RunDfc("plot trajectories " + data + " --env pointmaze-tworoute-v0 --out " + pdf).exit_code,
      0);
  EXPECT_TRUE(ReadFile(pdf).starts_with("%PDF-"));

  // Without --out: FILE with .png.
  const std::string beside = TempPath("plot_tworoute.png");
  std::filesystem::remove(beside);
  ASSERT_EQ(RunDfc("plot trajectories " + data + " --env pointmaze-tworoute-v0").exit_code, 0);
  EXPECT_TRUE(StartsWithPngSignature(beside));
}

TEST(DfcCliTest, PlotTrajectoriesRefusesBadArgumentsNamingThem) {
  const std::string data = TempPath("plot_bad.npz");
  ASSERT_TRUE(dfc::replay::SaveDataset(TwoEpisodes(), data).ok());
  const CommandResult jpg = RunDfc("plot trajectories " + data +
                                   " --env pointmaze-tworoute-v0 --out " + TempPath("x.jpg"));
  EXPECT_NE(jpg.exit_code, 0);
  EXPECT_NE(jpg.output.find(".jpg"), std::string::npos) << jpg.output;
  EXPECT_FALSE(std::filesystem::exists(TempPath("x.jpg")));

  const CommandResult env = RunDfc("plot trajectories " + data + " --env no-such-maze-v0");
  EXPECT_EQ(env.exit_code, 2);
  EXPECT_NE(env.output.find("no-such-maze-v0"), std::string::npos) << env.output;

  const std::string missing = TempPath("plot_missing.npz");
  const CommandResult file =
      RunDfc("plot trajectories " + missing + " --env pointmaze-tworoute-v0");
  EXPECT_EQ(file.exit_code, 1);
  EXPECT_NE(file.output.find(missing), std::string::npos) << file.output;
  EXPECT_EQ(RunDfc("plot trajectories " + data).exit_code, 2);  // --env is required
}

// A run directory with hand-written logs in MetricsLog's layout.
std::string PlotRunDir(const std::string& name, bool with_return = true) {
  const std::string dir = TempPath(name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/eval.csv")
      << (with_return ? "step,wall_s,success,success_std,return_mean,return_std,length_mean,"
                        "episodes,eval_seconds\n"
                        "0,1,0,0,-1000,0,1000,10,2\n"
                        "100,5,20,40,-850,300,850,10,2\n"
                        "200,9,60,49,-500,380,500,10,2\n"
                        "300,13,90,30,-200,250,200,10,2\n"
                      : "step,wall_s,success\n0,1,0\n100,5,20\n");
  std::ofstream(dir + "/metrics.csv") << "step,wall_s,critic_loss,actor_loss,steps_per_s\n"
                                         "50,0.5,2.5,-1.0,400\n"
                                         "100,1.0,1.5,,410\n"
                                         "150,1.5,1.2,-3.0,405\n"
                                         "200,2.0,0.9,-4.5,399\n";
  return dir;
}

TEST(DfcCliTest, PlotCurvesWritesSuccessReturnAndMetricsFigures) {
  const std::string dir = PlotRunDir("plot_run");
  const CommandResult run = RunDfc("plot curves " + dir + " --online-start 150");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* name : {"/curves.png", "/curves-return.png", "/curves-metrics.png"}) {
    EXPECT_TRUE(StartsWithPngSignature(dir + name)) << name;
    EXPECT_NE(run.output.find(dir + name), std::string::npos) << run.output;
  }

  const std::string svg = TempPath("plot_curves.svg");
  const CommandResult as_svg = RunDfc("plot curves " + dir + " --online-start 150 --out " + svg);
  ASSERT_EQ(as_svg.exit_code, 0) << as_svg.output;
  // cairo's SVGs set text as glyph outlines: the labels themselves are checked on the figures'
  // canvases (tests/deploy/figures_test.cc); here the documents' shape.
  const std::string success = ReadFile(svg);
  EXPECT_NE(success.find("width=\"800px\" height=\"500px\""), std::string::npos);
  EXPECT_NE(success.find("stroke-dasharray"), std::string::npos);  // the "online" marker
  EXPECT_NE(success.find("<symbol overflow=\"visible\" id=\"glyph"), std::string::npos);
  const std::string metrics = ReadFile(TempPath("plot_curves-metrics.svg"));
  // critic_loss, actor_loss, steps_per_s: one 420 x 280 panel each, in one row.
  EXPECT_NE(metrics.find("width=\"1260px\" height=\"280px\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(TempPath("plot_curves-return.svg")));
}

// Whether `img` has a pixel of exactly `c` (a line drawn in that colour).
bool HasColour(const dfc::plot::Image& img, dfc::plot::Rgb c) {
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (img.At(x, y) == c) return true;
    }
  }
  return false;
}

TEST(DfcCliTest, ReportLinksFiguresThatDecodeWithTheirCriticsDrawn) {
  const std::string data = TempPath("report_tworoute.npz"), run = TempPath("report_run");
  std::filesystem::remove_all(run);
  ASSERT_EQ(
      RunDfc("dataset generate --env pointmaze-tworoute-v0 --episodes 2 --out " + data).exit_code,
      0);
  const CommandResult train =
      RunDfc("train --agent dfc --dataset " + data +
             " --env pointmaze-tworoute-v0 --set hidden_dims=16 --set num_return_samples=6"
             " --set flow_steps=2 --set batch_size=16 --steps 5 --out " +
             run);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const CommandResult report = RunDfc("report " + run + " --episodes 1");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  const std::string md = ReadFile(run + "/report/report.md");
  for (const char* name : {"metrics.png", "trajectories.png", "returns-0.png", "returns-1.png"}) {
    EXPECT_NE(md.find(std::string("](") + name + ")"), std::string::npos) << name << "\n" << md;
    const auto png = dfc::plot::DecodePng(ReadFile(run + "/report/" + name));
    ASSERT_TRUE(png.ok()) << name << ": " << png.status().message();
    EXPECT_GT(png->width, 400) << name;
    EXPECT_GT(png->height, 200) << name;
  }
  // The return distributions: 800 x 500 CDFs of both critics, main in palette blue, flow in
  // orange.
  const auto returns = dfc::plot::DecodePng(ReadFile(run + "/report/returns-0.png"));
  ASSERT_TRUE(returns.ok());
  EXPECT_EQ(returns->width, 800);
  EXPECT_EQ(returns->height, 500);
  EXPECT_TRUE(HasColour(*returns, dfc::plot::PaletteColor(0)));
  EXPECT_TRUE(HasColour(*returns, dfc::plot::PaletteColor(1)));
}

TEST(DfcCliTest, PlotCurvesFailsNamingTheMissingFileOrColumn) {
  const std::string empty = TempPath("plot_empty_run");
  std::filesystem::remove_all(empty);
  std::filesystem::create_directories(empty);
  const CommandResult none = RunDfc("plot curves " + empty);
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("eval.csv"), std::string::npos) << none.output;
  EXPECT_NE(none.output.find("metrics.csv"), std::string::npos) << none.output;

  const std::string dir = PlotRunDir("plot_no_return", /*with_return=*/false);
  const CommandResult column = RunDfc("plot curves " + dir);
  EXPECT_EQ(column.exit_code, 1);
  EXPECT_NE(column.output.find("return_mean"), std::string::npos) << column.output;
  EXPECT_NE(column.output.find("eval.csv"), std::string::npos) << column.output;

  const CommandResult jpg = RunDfc("plot curves " + dir + " --out " + dir + "/c.jpg");
  EXPECT_NE(jpg.exit_code, 0);
  EXPECT_NE(jpg.output.find(".jpg"), std::string::npos) << jpg.output;
  EXPECT_EQ(RunDfc("plot curves " + TempPath("plot_no_such_dir")).exit_code, 1);
}

}  // namespace
