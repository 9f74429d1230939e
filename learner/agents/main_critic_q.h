// The actor's Q term through a distributional one-step main critic, shared by DFC and DC:
//   Q(s, a_pi) = mean over the batch and the M samples of Z(s, a_pi, xi_i)  (quantile head: the M
//   outputs), and dLoss/da_pi for the actor's loss term -Q, summed over each transition's rows.
// The critic is frozen here (input gradient only); `input` holds its rows at (s, a_pi).
#pragma once

#include <algorithm>

#include "common/nn/mlp.h"
#include "learner/agents/rows.h"

namespace dfc::learner {

// rows = batch (quantile head) or batch * m (noise input); q_grad: batch * m scratch; dq_dinput:
// rows x input width scratch; dq_da: batch x a output. Returns Q. With `normalize` (the config's
// normalize_q_loss) the loss term is lam * -Q, lam = stop_grad(1 / mean_b |Q_b|) with Q_b the
// transition's sample mean (FQL's normalisation, on the value this actor maximises); *q_scale
// gets lam (1 without normalize).
template <typename T>
double MainCriticQGradient(nn::Mlp<T>& main, nn::MlpWorkspace<T>& ws, const T* input, int batch,
                           int m, bool quantile_head, int s, int a, bool normalize, T* q_grad,
                           T* dq_dinput, T* dq_da, double* q_scale) {
  const long bm = static_cast<long>(batch) * m;
  const int rows = quantile_head ? batch : static_cast<int>(bm);
  const T* z = main.Forward(input, rows, ws);
  double q_abs = 0;
  const double q = MeanOfTransitionMeans(z, batch, m, &q_abs);
  *q_scale = normalize ? 1.0 / std::max(q_abs, 1e-6) : 1.0;
  // d(-lam mean_b mean_i Z)/dZ
  std::fill_n(q_grad, bm, static_cast<T>(-*q_scale) / static_cast<T>(bm));
  main.Backward(q_grad, ws, dq_dinput, nn::GradMode::kInputOnly);
  std::fill_n(dq_da, static_cast<long>(batch) * a, T(0));
  const int width = quantile_head ? s + a : s + a + 1;
  SumActionColumns(dq_dinput, batch, quantile_head ? 1 : m, width, s, a, dq_da);
  return q;
}

}  // namespace dfc::learner
