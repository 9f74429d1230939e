// The losses of FQL and DFC with their gradients with respect to the network outputs. Templated on
// the scalar type: float in training, double in the finite-difference tests. Each returns the loss
// value and writes dLoss/dPrediction into a caller-owned buffer; no allocation.
//
//   MseLoss:            mean over n of (pred - target)^2 (FQL's critic, both flow-matching losses
//                       and the distillation term, each with FQL's "mean over every element").
//   QuantileHuberLoss:  DFC's main-critic loss for one batch of B transitions with M predicted
//                       samples and M Bellman samples each:
//                         L = mean_b (1/M^2) sum_i sum_j rho_i(target_bj - pred_b(i)),
//                         rho_i(u) = |tau_i - 1{u < 0}| * H(u),  tau_i = (2i - 1) / (2M),
//                         H(u) = u^2/2 (|u| <= kappa), kappa (|u| - kappa/2) otherwise.
//                       With sort = true (the noise-input critic, docs/readings.md A1)
//                       pred_b(i) is the i-th smallest of the M predictions: the gradient of a sort
//                       is the permutation, so each prediction receives the gradient of the rank it
//                       holds. With sort = false (the M-output quantile head) output i is quantile
//                       i.
#pragma once

namespace dfc::learner {

template <typename T>
double MseLoss(const T* pred, const T* target, long n, T* grad);

// pred, target and grad are B x M row-major; order is scratch for B x M ints (sort permutations).
template <typename T>
double QuantileHuberLoss(const T* pred, const T* target, int batch, int m, double kappa, bool sort,
                         int* order, T* grad);

}  // namespace dfc::learner
