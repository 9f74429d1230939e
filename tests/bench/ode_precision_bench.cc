// The return ODE's time and error per path (docs/performance.md, "bf16 inference"): DFC's target
// critic field at the paper's size (39 -> [512x4, LN] -> 1, Glorot init, seed 1), K = 10 Euler
// steps over 13,056 rows, in fp32 classic, fp32 Strassen and bf16 classic (the native kernel where
// the active set has one, else the emulation, which is not timed: it is no speed reference). The
// error of each against the double-precision IntegrateEuler on the first `--check-rows` rows
// (default 448): max and rms of |dx|, and relative to std(x). Time: best of `--reps` (default 3)
// on 1 and 2 threads. Not run by ctest:
//   build/tests/bench/ode_precision_bench [--check-rows N] [--reps N]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/nn/gemm.h"
#include "common/nn/gemm_bf16.h"
#include "common/nn/isa.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/mlp.h"
#include "common/perf/nn_cases.h"
#include "common/rng.h"

namespace dfc {
namespace {

using perf::RandomInput;

struct Path {
  const char* name;
  nn::MatmulAlgorithm algorithm;
  nn::MatmulPrecision precision;
};

int Main(int argc, char** argv) {
  int check_rows = 448, reps = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--check-rows") == 0) {
      check_rows = std::atoi(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--reps") == 0) {
      reps = std::atoi(argv[i + 1]);
    } else {
      std::fprintf(stderr, "unknown flag %s (flags: --check-rows N, --reps N)\n", argv[i]);
      return 2;
    }
  }
  const int rows = 13056, steps = 10;
  const nn::MlpSpec spec = perf::PaperCriticSpec();
  nn::Mlp<float> field(spec, 1);
  nn::Mlp<double> reference(spec, 1);
  for (std::size_t i = 0; i < field.params().size(); ++i) reference.params()[i] = field.params()[i];
  const int w = spec.input_dim;
  auto input = RandomInput(static_cast<std::size_t>(rows) * w, 2);
  const std::vector<float> x0 = RandomInput(rows, 3);
  // The double reference on the checked rows.
  std::vector<double> in_d(input.begin(), input.begin() + static_cast<long>(check_rows) * w);
  std::vector<double> ref(x0.begin(), x0.begin() + check_rows), vel(check_rows);
  auto ws_d = reference.MakeInferenceWorkspace(check_rows);
  reference.IntegrateEuler(in_d.data(), ref.data(), check_rows, steps, vel.data(), ws_d);
  double mean = 0, var = 0;
  for (double v : ref) mean += v / check_rows;
  for (double v : ref) var += (v - mean) * (v - mean) / (check_rows - 1);
  const double sd = std::sqrt(var);
  if (!nn::Bf16Available()) nn::SetBf16Emulation(true);
  std::printf(
      "kernel set %s, float %s, bf16 %s%s; %d rows, K %d, %s; error over %d rows "
      "(std(x) %.4f)\n",
      nn::KernelIsaName(nn::ActiveIsa()), nn::SgemmKernelName().c_str(),
      nn::Bf16KernelName().c_str(), nn::Bf16Emulated() ? " (emulated)" : "", rows, steps,
      spec.DebugString().c_str(), check_rows, sd);
  const double gflop = 2.0 * field.MacsPerRow() * rows * steps / 1e9;
  const Path paths[] = {
      {"fp32 classic", nn::MatmulAlgorithm::kClassic, nn::MatmulPrecision::kFp32},
      {"fp32 strassen", nn::MatmulAlgorithm::kStrassen, nn::MatmulPrecision::kFp32},
      {"bf16 classic", nn::MatmulAlgorithm::kClassic, nn::MatmulPrecision::kBf16Inference},
  };
  std::vector<float> x(rows), scratch(rows);
  for (const Path& p : paths) {
    auto ws = field.MakeInferenceWorkspace(rows, p.algorithm, p.precision);
    const bool timed = p.precision == nn::MatmulPrecision::kFp32 || !nn::Bf16Emulated();
    const int run_rows = timed ? rows : check_rows;
    double best[2] = {0, 0};
    for (int threads = 1; threads <= 2; ++threads) {
      omp_set_num_threads(threads);
      best[threads - 1] = 1e30;
      for (int r = 0; r < (timed ? reps : 1); ++r) {
        std::copy(x0.begin(), x0.end(), x.begin());
        const auto t0 = std::chrono::steady_clock::now();
        field.IntegrateEuler(input.data(), x.data(), run_rows, steps, scratch.data(), ws);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        best[threads - 1] = std::min(best[threads - 1], s);
      }
      if (!timed) break;
    }
    double max_err = 0, sq = 0;
    for (int i = 0; i < check_rows; ++i) {
      const double e = std::abs(double(x[i]) - ref[i]);
      max_err = std::max(max_err, e);
      sq += e * e;
    }
    const double rms = std::sqrt(sq / check_rows);
    std::printf("%-14s ", p.name);
    if (timed) {
      std::printf("1 thread %7.1f ms (%5.0f GFLOP/s), 2 threads %7.1f ms (%5.0f GFLOP/s); ",
                  best[0] * 1e3, gflop / best[0], best[1] * 1e3, gflop / best[1]);
    } else {
      std::printf("(emulated: not timed); ");
    }
    std::printf("error max %.3g rms %.3g (max/std %.3g, rms/std %.3g)\n", max_err, rms,
                max_err / sd, rms / sd);
  }
  return 0;
}

}  // namespace
}  // namespace dfc

int main(int argc, char** argv) { return dfc::Main(argc, argv); }
