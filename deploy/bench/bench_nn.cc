#include "deploy/bench/bench_nn.h"

#include <omp.h>

#include <Eigen/Core>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/nn/gemm.h"
#include "common/nn/gemm_bf16.h"
#include "common/nn/isa.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/mlp.h"
#include "common/perf/bf16_peak.h"
#include "common/perf/fma_peak.h"
#include "common/perf/nn_cases.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "deploy/cli/command.h"

namespace dfc::deploy {
namespace {

struct Options {
  bool json = false;
  std::vector<int> threads = {1, 2};
  std::vector<int> rows = {256, 13056};
  int repetitions = 7;
  double min_seconds = 0.3;  // per case: repeat until both counts are met
};

struct Result {
  std::string name;
  int rows = 0;
  int threads = 0;
  perf::SampleStats seconds;
  double flops = 0;
  double vs_eigen = 0;  // Eigen's time over ours, for the GEMM baseline pair (0: not measured)
};

// Times fn: one warm-up call, then at least `repetitions` calls and `min_seconds` in all.
template <typename Fn>
perf::SampleStats Time(const Options& options, Fn&& fn) {
  fn();
  std::vector<double> samples;
  perf::Stopwatch total;
  while (static_cast<int>(samples.size()) < options.repetitions ||
         total.Seconds() < options.min_seconds) {
    perf::Stopwatch sw;
    fn();
    samples.push_back(sw.Seconds());
    if (samples.size() > 100000) break;
  }
  return perf::Summarize(samples);
}

using perf::RandomInput;

void Report(const Options& options, const Result& r, double peak_gflops) {
  const double gflops = r.flops / r.seconds.median * 1e-9;
  if (options.json) {
    nlohmann::json line = {{"case", r.name},
                           {"rows", r.rows},
                           {"threads", r.threads},
                           {"seconds", r.seconds.median},
                           {"seconds_min", r.seconds.min},
                           {"seconds_max", r.seconds.max},
                           {"gflops", gflops},
                           {"peak_fraction", gflops / peak_gflops}};
    if (r.vs_eigen > 0) line["speedup_vs_eigen"] = r.vs_eigen;
    std::cout << line.dump() << std::endl;
  } else {
    std::printf("%-16s %6d %7d %12.3f %9.3f-%-9.3f %9.1f %7.1f%%", r.name.c_str(), r.rows,
                r.threads, r.seconds.median * 1e3, r.seconds.min * 1e3, r.seconds.max * 1e3, gflops,
                100.0 * gflops / peak_gflops);
    if (r.vs_eigen > 0) std::printf("   %.2fx Eigen", r.vs_eigen);
    std::printf("\n");
  }
}

int Run(const Options& options) {
  nn::Mlp<float> critic(perf::PaperCriticSpec(), 1);
  const nn::Mlp<float> actor(perf::PaperActorSpec(), 2);
  // The bf16 rows run only where the active set has bf16 dot products of its own (not emulated).
  const bool bf16 = nn::Bf16Available() && !nn::Bf16Emulated();
  int max_rows = 1;
  for (int r : options.rows) max_rows = std::max(max_rows, r);
  if (!options.json) {
    std::printf(
        "dfc bench nn: critic %s, actor %s; kernel set %s (DFC_KERNELS=auto|avx512_bf16|avx512|"
        "avx2|portable), GEMM kernel %s, bf16 GEMM kernel %s; matmul_precision bf16_inference "
        "here: %s\n",
        critic.spec().DebugString().c_str(), actor.spec().DebugString().c_str(),
        nn::KernelIsaName(nn::ActiveIsa()), nn::SgemmKernelName().c_str(),
        bf16 ? nn::Bf16KernelName().c_str() : "none (the kernel set has no bf16 dot products)",
        nn::DescribePrecision(nn::MatmulPrecision::kBf16Inference).c_str());
    std::printf("allocating workspaces for %d rows...\n", max_rows);
  }
  auto ws = critic.MakeWorkspace(max_rows);
  auto iws = critic.MakeInferenceWorkspace(max_rows);
  // The bf16 forward's workspace (mlp.h): made only where the rows run.
  auto iws16 = critic.MakeInferenceWorkspace(bf16 ? max_rows : 1, nn::MatmulAlgorithm::kClassic,
                                             nn::MatmulPrecision::kBf16Inference);
  auto actor_ws = actor.MakeInferenceWorkspace(1);
  const auto x = RandomInput(static_cast<std::size_t>(max_rows) * 39, 3);
  const auto dy = RandomInput(static_cast<std::size_t>(max_rows), 4);
  const auto obs = RandomInput(37, 5);
  std::vector<float> y(max_rows), dx(static_cast<std::size_t>(max_rows) * 39), action(8);
  // The baseline GEMM pair: one hidden layer's (rows x 512) . (512 x 512) through our Sgemm and
  // through Eigen's own GEMM, timed side by side.
  const auto gemm_a = RandomInput(static_cast<std::size_t>(max_rows) * 512, 6);
  const auto gemm_b = RandomInput(512 * 512, 7);
  std::vector<float> gemm_c(static_cast<std::size_t>(max_rows) * 512);
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  for (int threads : options.threads) {
    omp_set_num_threads(threads);
    const perf::FmaPeak peak = perf::MeasureFmaPeak(threads);
    const perf::Bf16Peak bf16_peak = bf16 ? perf::MeasureBf16Peak(threads) : perf::Bf16Peak{};
    if (options.json) {
      std::cout << nlohmann::json{{"case", "fma_peak"},
                                  {"threads", threads},
                                  {"isa", peak.isa},
                                  {"kernels", nn::KernelIsaName(nn::ActiveIsa())},
                                  {"gflops", peak.gflops},
                                  {"gemm_kernel", nn::SgemmKernelName()}}
                       .dump()
                << std::endl;
      nlohmann::json line = {{"case", "bf16_peak"},
                             {"threads", threads},
                             {"kernels", nn::KernelIsaName(nn::ActiveIsa())},
                             {"available", bf16}};
      if (bf16) {
        line["gflops"] = bf16_peak.gflops;
        line["gemm_kernel"] = nn::Bf16KernelName();
      }
      std::cout << line.dump() << std::endl;
    } else {
      std::printf("\nthreads %d: float32 FMA peak %.1f GFLOP/s (%s)", threads, peak.gflops,
                  peak.isa.c_str());
      if (bf16) {
        std::printf(", bf16 dot-product peak %.1f GFLOP/s (vdpbf16ps)\n", bf16_peak.gflops);
      } else {
        std::printf("; no bf16 rows: kernel set %s has no bf16 dot products\n",
                    nn::KernelIsaName(nn::ActiveIsa()));
      }
      std::printf("%-16s %6s %7s %12s %19s %9s %8s\n", "case", "rows", "threads", "median ms",
                  "min-max ms", "GFLOP/s", "of peak");
    }
    for (int rows : options.rows) {
      const double gemm_flops = 2.0 * rows * 512.0 * 512.0;
      Result ours{"gemm_512", rows, threads, {}, gemm_flops};
      ours.seconds = Time(options, [&] {
        nn::Sgemm(nn::Trans::kNo, nn::Trans::kNo, rows, 512, 512, 1.0f, gemm_a.data(), 512,
                  gemm_b.data(), 512, 0.0f, gemm_c.data(), 512);
      });
      Result eigen{"gemm_512_eigen", rows, threads, {}, gemm_flops};
      eigen.seconds = Time(options, [&] {
        Eigen::Map<RowMajor> c(gemm_c.data(), rows, 512);
        c.noalias() = Eigen::Map<const RowMajor>(gemm_a.data(), rows, 512) *
                      Eigen::Map<const RowMajor>(gemm_b.data(), 512, 512);
      });
      ours.vs_eigen = eigen.seconds.median / ours.seconds.median;
      Report(options, ours, peak.gflops);
      Report(options, eigen, peak.gflops);
      if (bf16) {
        // The same product with bf16 inputs (A and B converted and B packed in every call), as a
        // fraction of the bf16 dot-product peak.
        Result half{"gemm_512_bf16", rows, threads, {}, gemm_flops};
        half.seconds = Time(options, [&] {
          nn::SgemmBf16(nn::Trans::kNo, nn::Trans::kNo, rows, 512, 512, 1.0f, gemm_a.data(), 512,
                        gemm_b.data(), 512, 0.0f, gemm_c.data(), 512);
        });
        Report(options, half, bf16_peak.gflops);
      }
      Result fwd{"mlp_fwd", rows, threads, {}, perf::ForwardFlops(critic, rows)};
      fwd.seconds = Time(options, [&] { critic.Infer(x.data(), rows, y.data(), iws); });
      Report(options, fwd, peak.gflops);
      if (bf16) {
        // Layers 1.. and the output layer on the bf16 GEMM (the first in float): against the bf16
        // peak, although a few of its FLOPs run in float.
        Result fwd16{"mlp_fwd_bf16", rows, threads, {}, perf::ForwardFlops(critic, rows)};
        fwd16.seconds = Time(options, [&] { critic.Infer(x.data(), rows, y.data(), iws16); });
        Report(options, fwd16, bf16_peak.gflops);
      }
      Result fb{"mlp_fwd_bwd", rows, threads, {}, perf::ForwardBackwardFlops(critic, rows)};
      fb.seconds = Time(options, [&] {
        critic.ZeroGrad();
        critic.Forward(x.data(), rows, ws);
        critic.Backward(dy.data(), ws, dx.data());
      });
      Report(options, fb, peak.gflops);
    }
    Result one{"actor_fwd_1row", 1, threads, {}, perf::ForwardFlops(actor, 1)};
    one.seconds = Time(options, [&] { actor.Infer(obs.data(), 1, action.data(), actor_ws); });
    Report(options, one, peak.gflops);
  }
  return 0;
}

}  // namespace

void AddBenchNnCommand(CLI::App& bench) {
  auto options = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "nn",
      "Time the MLP forward, forward+backward (DFC critic [512]x4 at 256 and 13056 rows) and "
      "the actor's one-row forward, against the FMA peak measured in the same run; where the "
      "kernel set has bf16 dot products, the 512-wide GEMM in bf16 against the bf16 peak");
  cmd->add_flag("--json", options->json, "One JSON object per line instead of a table");
  cmd->add_option("--threads", options->threads, "OpenMP thread counts to run, side by side")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--rows", options->rows, "Batch sizes (rows) for the critic cases")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--repetitions", options->repetitions, "Timed calls per case (at least)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--min-seconds", options->min_seconds, "Timed seconds per case (at least)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  OnRun(cmd, [options] { return Run(*options); });
}

}  // namespace dfc::deploy
