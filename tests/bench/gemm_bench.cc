// Sgemm throughput (GFLOP/s) on the MLP's hot shapes at 1 and 2 threads, and the single-row actor
// chain. Run e.g.
//   build/tests/bench/gemm_bench --benchmark_counters_tabular=true --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
// The thread count is a benchmark argument (omp_set_num_threads), so 1 and 2 run side by side.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/nn/gemm.h"
#include "common/nn/gemm_kernels.h"
#include "common/rng.h"

namespace dfc::nn {
namespace {

void Fill(AlignedBuffer<float>& buffer, std::uint64_t seed) {
  Rng rng(seed);
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = static_cast<float>(rng.Normal());
}

// One product, op(A) m x k times op(B) k x n, with tight leading dimensions.
void RunGemm(benchmark::State& state, Trans ta, Trans tb, int m, int n, int k, float beta,
             bool with_bias) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  AlignedBuffer<float> a(static_cast<std::size_t>(m) * k), b(static_cast<std::size_t>(k) * n),
      c(static_cast<std::size_t>(m) * n), bias(n);
  Fill(a, 1);
  Fill(b, 2);
  Fill(c, 3);
  Fill(bias, 4);
  const int lda = ta == Trans::kNo ? k : m;
  const int ldb = tb == Trans::kNo ? n : k;
  for (auto _ : state) {
    Sgemm(ta, tb, m, n, k, 1.0f, a.data(), lda, b.data(), ldb, beta, c.data(), n,
          with_bias ? bias.data() : nullptr);
    benchmark::ClobberMemory();
  }
  state.counters["GFLOPS"] =
      benchmark::Counter(2.0e-9 * m * n * k, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(SgemmKernelName());
}

// Forward: Y[rows x n] = X[rows x k] * W[k x n] + bias.
void BM_Forward(benchmark::State& state) {
  RunGemm(state, Trans::kNo, Trans::kNo, static_cast<int>(state.range(1)),
          static_cast<int>(state.range(2)), static_cast<int>(state.range(3)), 0.0f, true);
}
// Input gradient: dX[rows x 512] = dY[rows x 512] * W^T, W stored 512 x 512.
void BM_InputGrad(benchmark::State& state) {
  RunGemm(state, Trans::kNo, Trans::kYes, static_cast<int>(state.range(1)),
          static_cast<int>(state.range(2)), static_cast<int>(state.range(3)), 0.0f, false);
}
// Weight gradient: dW[k_in x n] += X^T * dY, X stored rows x k_in, so k = rows.
void BM_WeightGrad(benchmark::State& state) {
  RunGemm(state, Trans::kYes, Trans::kNo, static_cast<int>(state.range(2)),
          static_cast<int>(state.range(3)), static_cast<int>(state.range(1)), 1.0f, false);
}

// Args: threads, rows, n, k (WeightGrad: threads, rows, m, n).
void HotShapes(benchmark::internal::Benchmark* b) {
  for (int rows : {256, 13056}) {
    for (int threads : {1, 2}) b->Args({threads, rows, 512, 512});
  }
  b->Unit(benchmark::kMicrosecond)->UseRealTime();
}
void ForwardEdgeShapes(benchmark::internal::Benchmark* b) {
  for (int rows : {256, 13056}) {
    for (int threads : {1, 2}) {
      b->Args({threads, rows, 512, 39});  // first layer
      b->Args({threads, rows, 8, 512});   // output layers
      b->Args({threads, rows, 1, 512});
    }
  }
  b->Unit(benchmark::kMicrosecond)->UseRealTime();
}
void WeightGradEdgeShapes(benchmark::internal::Benchmark* b) {
  for (int rows : {256, 13056}) {
    for (int threads : {1, 2}) {
      b->Args({threads, rows, 39, 512});
      b->Args({threads, rows, 512, 8});
    }
  }
  b->Unit(benchmark::kMicrosecond)->UseRealTime();
}
BENCHMARK(BM_Forward)->Apply(HotShapes);
BENCHMARK(BM_InputGrad)->Apply(HotShapes);
BENCHMARK(BM_WeightGrad)->Apply(HotShapes);
BENCHMARK(BM_Forward)->Apply(ForwardEdgeShapes);
BENCHMARK(BM_WeightGrad)->Apply(WeightGradEdgeShapes);

// The actor's per-step inference: one observation through 37 -> 512 -> 512 -> 512 -> 512 -> 8.
void BM_SingleRowChain(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const int widths[] = {37, 512, 512, 512, 512, 8};
  constexpr int kLayers = 5;
  std::vector<AlignedBuffer<float>> weights, biases, acts;
  double flops = 0;
  for (int l = 0; l < kLayers; ++l) {
    weights.emplace_back(static_cast<std::size_t>(widths[l]) * widths[l + 1]);
    biases.emplace_back(widths[l + 1]);
    Fill(weights.back(), 10 + l);
    Fill(biases.back(), 20 + l);
    flops += 2.0 * widths[l] * widths[l + 1];
  }
  for (int l = 0; l <= kLayers; ++l) acts.emplace_back(widths[l]);
  Fill(acts[0], 5);
  for (auto _ : state) {
    for (int l = 0; l < kLayers; ++l) {
      Sgemm(Trans::kNo, Trans::kNo, 1, widths[l + 1], widths[l], 1.0f, acts[l].data(), widths[l],
            weights[l].data(), widths[l + 1], 0.0f, acts[l + 1].data(), widths[l + 1],
            biases[l].data());
    }
    benchmark::ClobberMemory();
  }
  state.counters["GFLOPS"] =
      benchmark::Counter(1e-9 * flops, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(SgemmKernelName());
}
BENCHMARK(BM_SingleRowChain)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace dfc::nn

// DFC_GEMM_KC / DFC_GEMM_MC / DFC_GEMM_NC override the blocking (for tuning runs).
int main(int argc, char** argv) {
  auto env = [](const char* name) {
    const char* v = std::getenv(name);
    return v != nullptr ? std::atoi(v) : 0;
  };
  dfc::nn::gemm_internal::SetBlocking(env("DFC_GEMM_KC"), env("DFC_GEMM_MC"), env("DFC_GEMM_NC"));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
