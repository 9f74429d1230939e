// Euler integration of a flow-matching vector field, FQL's sampler (docs/readings.md F5):
//   x <- x0; for k = 0 .. K-1: x <- x + v(cond, x, k / K) / K
// over an Mlp whose input row is [cond | x | t]. The caller fills the cond columns of `input` once
// (they do not change between steps); Mlp::IntegrateEuler does the rest (float: fused row blocks
// through all K steps, the conditioning's first-layer share computed once). Used for the BC flow
// policy's distillation target (cond = s, x = action) and for DFC's return samples (cond = (s',
// a'), x = z, over B x M rows). Final clipping is the caller's (FQL clips actions to [-1, 1];
// returns are not clipped).
#pragma once

#include "common/nn/mlp.h"
#include "common/rng.h"

namespace dfc::learner {

// input: rows x (cond_dim + x_dim + 1), cond columns filled; x: rows x x_dim, in/out;
// velocity: rows x x_dim scratch.
template <typename T>
void EulerIntegrate(const nn::Mlp<T>& field, int rows, int cond_dim, int x_dim, int steps, T* input,
                    T* x, T* velocity, nn::InferenceWorkspace<T>& ws);

// M return samples of a flow critic at one (s, a): the K-step ODE from M fresh N(0, 1) starts,
// sorted ascending into `out` (M). input: M x (s + a + 2) and velocity: M scratch buffers.
template <typename T>
void SampleFlowReturns(const nn::Mlp<T>& field, const T* obs, const T* action, int s, int a, int m,
                       int steps, Rng& rng, T* input, T* velocity, T* out);

}  // namespace dfc::learner
