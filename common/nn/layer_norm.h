// LayerNorm over the features of one row, Flax's nn.LayerNorm as FQL's critics use it: epsilon
// 1e-6, learnable scale (gamma, init 1) and bias (beta, init 0).
//
//   mean = sum(x)/n, var = sum((x - mean)^2)/n, rstd = 1/sqrt(var + eps)
//   xhat = (x - mean) * rstd,  y = gamma * xhat + beta
//
// The variance is computed in two passes over the row (it is in L1), which is the same quantity
// Flax computes as E[x^2] - E[x]^2 with less cancellation. The forward serves the double path;
// float hidden layers go through GeluLayerNormRows (gelu_tail.h), which gathers E[x^2] - E[x]^2 in
// its GELU pass as Flax does. Backward:
//   dgamma += dy * xhat, dbeta += dy, g = dy * gamma,
//   dx = rstd * (g - mean(g) - xhat * mean(g * xhat)).
// Stateless row kernels; thread-safe on disjoint rows.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace dfc::nn {

template <typename T>
inline constexpr T kLayerNormEps = T(1e-6);

// Normalises one row of n values. Writes xhat when not null, y always; y may alias x. Returns rstd.
template <typename T>
inline T LayerNormRowForward(const T* x, int n, const T* gamma, const T* beta, T* xhat, T* y) {
  using Arr = Eigen::Array<T, Eigen::Dynamic, 1>;
  Eigen::Map<const Arr> xv(x, n);
  const T mean = xv.sum() / T(n);
  const T var = (xv - mean).square().sum() / T(n);
  const T rstd = T(1) / std::sqrt(var + kLayerNormEps<T>);
  Eigen::Map<const Arr> g(gamma, n), b(beta, n);
  if (xhat != nullptr) {
    Eigen::Map<Arr> xh(xhat, n);
    xh = (xv - mean) * rstd;
    Eigen::Map<Arr>(y, n) = g * xh + b;
  } else {
    Eigen::Map<Arr>(y, n) = g * ((xv - mean) * rstd) + b;
  }
  return rstd;
}

// Backward of one row. dgamma / dbeta are accumulated (+=) when not null; dx may alias dy.
template <typename T>
inline void LayerNormRowBackward(const T* dy, const T* xhat, T rstd, const T* gamma, int n, T* dx,
                                 T* dgamma, T* dbeta) {
  using Arr = Eigen::Array<T, Eigen::Dynamic, 1>;
  Eigen::Map<const Arr> dyv(dy, n), xh(xhat, n), g(gamma, n);
  if (dgamma != nullptr) Eigen::Map<Arr>(dgamma, n) += dyv * xh;
  if (dbeta != nullptr) Eigen::Map<Arr>(dbeta, n) += dyv;
  const T mean_g = (dyv * g).sum() / T(n);
  const T mean_gx = (dyv * g * xh).sum() / T(n);
  Eigen::Map<Arr>(dx, n) = rstd * (dyv * g - mean_g - xh * mean_gx);
}

}  // namespace dfc::nn
