#include "common/nn/adam.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "common/check.h"
#include "common/nn/elementwise.h"
#include "common/parallel.h"

namespace dfc::nn {

template <typename T>
Adam<T>::Adam(std::size_t size, AdamOptions options) : options_(options), m_(size), v_(size) {
  DFC_CHECK(options.learning_rate > 0 && options.beta1 >= 0 && options.beta1 < 1 &&
            options.beta2 >= 0 && options.beta2 < 1 && options.eps >= 0)
      << "invalid Adam options";
}

template <typename T>
void Adam<T>::Step(std::span<T> params, std::span<const T> grads) {
  DFC_CHECK(params.size() == m_.size() && grads.size() == m_.size())
      << "Adam sized for " << m_.size() << " parameters, given " << params.size() << " / "
      << grads.size();
  ++step_;
  // Bias corrections in double, then folded into two per-step scalars:
  //   p -= lr / c1 * m / (sqrt(v) / sqrt(c2) + eps)
  const double c1 = 1.0 - std::pow(options_.beta1, static_cast<double>(step_));
  const double c2 = 1.0 - std::pow(options_.beta2, static_cast<double>(step_));
  const T step_size = static_cast<T>(options_.learning_rate / c1);
  const T inv_sqrt_c2 = static_cast<T>(1.0 / std::sqrt(c2));
  const T b1 = static_cast<T>(options_.beta1), b2 = static_cast<T>(options_.beta2);
  const T one_minus_b1 = static_cast<T>(1.0 - options_.beta1);
  const T one_minus_b2 = static_cast<T>(1.0 - options_.beta2);
  const T eps = static_cast<T>(options_.eps);
  T* p = params.data();
  const T* g = grads.data();
  T* m = m_.data();
  T* v = v_.data();
  const long n = static_cast<long>(m_.size());
  if constexpr (std::is_same_v<T, float>) {
    // The active kernel set's copy of the loop below (elementwise.h): the same arithmetic.
    const AdamScalars s{b1, b2, one_minus_b1, one_minus_b2, step_size, inv_sqrt_c2, eps};
    ForEachElementChunk(n, [&](long begin, long end) { AdamUpdate(begin, end, p, g, m, v, s); });
    return;
  }
  ForEachElementChunk(n, [&](long begin, long end) {
#pragma omp simd
    for (long i = begin; i < end; ++i) {
      m[i] = b1 * m[i] + one_minus_b1 * g[i];
      v[i] = b2 * v[i] + one_minus_b2 * g[i] * g[i];
      p[i] -= step_size * m[i] / (std::sqrt(v[i]) * inv_sqrt_c2 + eps);
    }
  });
}

template class Adam<float>;
template class Adam<double>;

}  // namespace dfc::nn
