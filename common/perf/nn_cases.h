// The network shapes the nn benchmarks time (`dfc bench nn` and tests/bench/nn_bench), and their
// FLOP counts, defined once so both report the same thing.
//
// - The DFC flow critic at the paper's size: input obs 29 + act 8 + z + tau = 39, hidden
//   [512]x4 with LayerNorm, output 1. At 13,056 rows (batch 256 x M 51 return samples) this is the
//   shape of DFC's target ODE and flow-matching passes; at 256 rows, of every per-batch network.
// - The one-step policy as an actor runs it: input obs 29 + noise 8 = 37, [512]x4 without
//   LayerNorm, output 8, one row (Eigen took 37.1 us for it on a Zen 5 core; `dfc bench nn`
//   measures it against Eigen in every run).
#pragma once

#include <cstdint>
#include <vector>

#include "common/nn/mlp.h"
#include "common/rng.h"

namespace dfc::perf {

// n standard-normal floats from `seed`: the benchmarks' inputs (the same values in every tool).
inline std::vector<float> RandomInput(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(rng.Normal());
  return v;
}

inline nn::MlpSpec PaperCriticSpec() {
  return {.input_dim = 39, .hidden = {512, 512, 512, 512}, .output_dim = 1, .layer_norm = true};
}
inline nn::MlpSpec PaperActorSpec() {
  return {.input_dim = 37, .hidden = {512, 512, 512, 512}, .output_dim = 8, .layer_norm = false};
}

// GEMM FLOPs of a forward pass over `rows` (2 per multiply-add).
template <typename T>
double ForwardFlops(const nn::Mlp<T>& mlp, int rows) {
  return 2.0 * mlp.MacsPerRow() * rows;
}
// GEMM FLOPs of forward + backward with parameter and input gradients: the backward does two
// products per layer (dW = x^T dy, dx = dy W^T), each as large as the forward's.
template <typename T>
double ForwardBackwardFlops(const nn::Mlp<T>& mlp, int rows) {
  return 3.0 * ForwardFlops(mlp, rows);
}

}  // namespace dfc::perf
