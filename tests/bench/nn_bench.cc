// Google Benchmark cases of the nn core, the same shapes as `dfc bench nn`
// (common/perf/nn_cases.h). Thread count is the benchmark's argument, so 1 and 2 threads run side
// by side:
//   build/tests/bench/nn_bench --benchmark_counters_tabular=true
// The GFLOP/s counter divides GEMM FLOPs by wall time; compare it with the FmaPeak rows.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "common/perf/fma_peak.h"
#include "common/perf/nn_cases.h"
#include "common/rng.h"

namespace dfc {
namespace {

using perf::RandomInput;

void SetFlops(benchmark::State& state, double flops_per_iteration) {
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops_per_iteration * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// Args: {rows, threads}
void BM_MlpFwd(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  nn::Mlp<float> mlp(perf::PaperCriticSpec(), 1);
  auto ws = mlp.MakeInferenceWorkspace(rows);
  auto x = RandomInput(static_cast<std::size_t>(rows) * 39, 2);
  std::vector<float> y(rows);
  for (auto _ : state) {
    mlp.Infer(x.data(), rows, y.data(), ws);
    benchmark::DoNotOptimize(y.data());
  }
  SetFlops(state, perf::ForwardFlops(mlp, rows));
}

void BM_MlpFwdBwd(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  nn::Mlp<float> mlp(perf::PaperCriticSpec(), 1);
  auto ws = mlp.MakeWorkspace(rows);
  auto x = RandomInput(static_cast<std::size_t>(rows) * 39, 2);
  auto dy = RandomInput(static_cast<std::size_t>(rows), 3);
  std::vector<float> dx(static_cast<std::size_t>(rows) * 39);
  for (auto _ : state) {
    mlp.ZeroGrad();
    mlp.Forward(x.data(), rows, ws);
    mlp.Backward(dy.data(), ws, dx.data());
    benchmark::DoNotOptimize(dx.data());
  }
  SetFlops(state, perf::ForwardBackwardFlops(mlp, rows));
}

// The actor's one-row forward. Args: {threads, mode}: 0 fp32 Infer; 1 bf16 Infer (packs the bf16
// kernels on every call); 2 bf16 InferPacked (packed once, as an actor can per weights update).
// The bf16 modes only where the active set has the native bf16 kernel.
void BM_ActorFwd1Row(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const int mode = static_cast<int>(state.range(1));
  if (mode != 0 && (!nn::Bf16Available() || nn::Bf16Emulated())) {
    state.SkipWithError("no native bf16 kernel on this set");
    return;
  }
  nn::Mlp<float> mlp(perf::PaperActorSpec(), 1);
  auto ws = mlp.MakeInferenceWorkspace(
      1, nn::MatmulAlgorithm::kClassic,
      mode != 0 ? nn::MatmulPrecision::kBf16Inference : nn::MatmulPrecision::kFp32);
  auto obs = RandomInput(37, 2);
  std::vector<float> action(8);
  mlp.PackForInference(ws);
  for (auto _ : state) {
    if (mode == 2) {
      mlp.InferPacked(obs.data(), 1, action.data(), ws);
    } else {
      mlp.Infer(obs.data(), 1, action.data(), ws);
    }
    benchmark::DoNotOptimize(action.data());
  }
  SetFlops(state, perf::ForwardFlops(mlp, 1));
  state.SetLabel(mode == 0 ? "fp32" : mode == 1 ? "bf16 Infer" : "bf16 InferPacked");
}

// Adam's plain Step against TryStep (the agents' undoable step: the undo copy and the gradient
// check in the same pass). Args: {parameters, threads, undoable}; 300K is FQL's cpu-small total,
// 800K one paper-size network.
void BM_Adam(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const bool undoable = state.range(2) != 0;
  nn::Adam<float> adam(n, {});
  std::vector<float> p = RandomInput(n, 3), g = RandomInput(n, 4);
  for (auto& x : g) x *= 1e-3f;
  for (auto _ : state) {
    if (undoable) {
      benchmark::DoNotOptimize(adam.TryStep(p, g));
      adam.Commit();
    } else {
      adam.Step(p, g);
    }
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Adam)
    ->ArgsProduct({{300000, 800000}, {1, 2}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

void BM_FmaPeak(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  double gflops = 0;
  for (auto _ : state) gflops = perf::MeasureFmaPeak(threads, 3).gflops;
  state.counters["GFLOP/s"] = gflops;
}

BENCHMARK(BM_FmaPeak)->Arg(1)->Arg(2)->Iterations(1)->UseRealTime();
// DFC's return ODE: K = 10 Euler steps of the critic field over 13,056 rows (256 x 51), the input
// rows' last two columns the state and time. Args: {threads, strassen, bf16}. Run it per kernel
// set (DFC_KERNELS) to see where the Strassen path pays. bf16 (a kBf16Inference workspace, which
// integrates classically) only where the active set has the native bf16 kernel.
void BM_ReturnOde(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const auto algorithm =
      state.range(1) != 0 ? nn::MatmulAlgorithm::kStrassen : nn::MatmulAlgorithm::kClassic;
  const bool bf16 = state.range(2) != 0;
  if (bf16 && (!nn::Bf16Available() || nn::Bf16Emulated())) {
    state.SkipWithError("no native bf16 kernel on this set");
    return;
  }
  if (bf16 && state.range(1) != 0) {
    state.SkipWithError("a bf16 workspace integrates classically: see {threads, 0, 1}");
    return;
  }
  const int rows = 13056, steps = 10;
  nn::Mlp<float> mlp(perf::PaperCriticSpec(), 1);
  auto ws = mlp.MakeInferenceWorkspace(
      rows, algorithm, bf16 ? nn::MatmulPrecision::kBf16Inference : nn::MatmulPrecision::kFp32);
  auto input = RandomInput(static_cast<std::size_t>(rows) * 39, 2);
  std::vector<float> x0 = RandomInput(rows, 3), x(rows), velocity(rows);
  for (auto _ : state) {
    x = x0;
    mlp.IntegrateEuler(input.data(), x.data(), rows, steps, velocity.data(), ws);
    benchmark::DoNotOptimize(x.data());
  }
  SetFlops(state, steps * perf::ForwardFlops(mlp, rows));
  std::string label = bf16 ? "bf16 classic"
                      : nn::StrassenEulerApplies(perf::PaperCriticSpec()) && state.range(1) != 0
                          ? "strassen"
                          : "classic";
  state.SetLabel(label);
}
BENCHMARK(BM_ReturnOde)
    ->ArgsProduct({{1, 2}, {0, 1}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_MlpFwd)
    ->ArgsProduct({{256, 13056}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MlpFwdBwd)
    ->ArgsProduct({{256, 13056}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ActorFwd1Row)
    ->ArgsProduct({{1, 2}, {0, 1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dfc

BENCHMARK_MAIN();
