// GELU with the tanh approximation, jax.nn.gelu's default (approximate=True), which FQL's MLPs use:
//
//   gelu(x)  = 0.5 x (1 + tanh(u)),  u = sqrt(2/pi) (x + 0.044715 x^3)
//   gelu'(x) = 0.5 (1 + t) + 0.5 x (1 - t^2) sqrt(2/pi) (1 + 3 * 0.044715 x^2),  t = tanh(u)
//
// Row kernels over contiguous arrays, through Eigen's packet tanh: the double (reference) path's
// GELU; float networks go through gelu_tail.h's passes of the active kernel set instead. The
// forward computes the derivative in the same pass, so the backward is one multiply and never
// re-evaluates tanh. Stateless and thread-safe.
#pragma once

#include <Eigen/Core>
#include <algorithm>

namespace dfc::nn {

// y[i] = gelu(x[i]) and, when dydx is not null, dydx[i] = gelu'(x[i]). dydx may alias x (y is
// written first, from x, then dydx overwrites x); y may alias x only when dydx is null.
template <typename T>
inline void GeluForward(const T* x, int n, T* y, T* dydx) {
  using Chunk = Eigen::Array<T, 256, 1>;  // fixed size: lives on the stack, never the heap
  using Map = Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>>;
  using ConstMap = Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>>;
  const T c = T(0.7978845608028654);  // sqrt(2/pi)
  const T k = T(0.044715);
  Chunk t_buf;
  for (int begin = 0; begin < n; begin += 256) {
    const int len = std::min(256, n - begin);
    ConstMap xv(x + begin, len);
    auto t = t_buf.head(len);
    t = (c * (xv + k * xv.cube())).tanh();
    Map(y + begin, len) = T(0.5) * xv * (T(1) + t);
    if (dydx != nullptr) {
      Map(dydx + begin, len) = T(0.5) * (T(1) + t) + T(0.5) * xv * (T(1) - t.square()) * c *
                                                         (T(1) + T(3) * k * xv.square());
    }
  }
}

// dx[i] = dy[i] * dydx[i] (the cached derivative from GeluForward). dx may alias dy.
template <typename T>
inline void GeluBackward(const T* dy, const T* dydx, int n, T* dx) {
  for (int i = 0; i < n; ++i) dx[i] = dy[i] * dydx[i];
}

}  // namespace dfc::nn
