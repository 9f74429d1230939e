#include "common/nn/adam.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "common/check.h"
#include "common/nn/elementwise.h"
#include "common/parallel.h"

namespace dfc::nn {

template <typename T>
Adam<T>::Adam(std::size_t size, AdamOptions options)
    : options_(options), m_(size), v_(size), saved_params_(size), saved_m_(size), saved_v_(size) {
  DFC_CHECK(options.learning_rate > 0 && options.beta1 >= 0 && options.beta1 < 1 &&
            options.beta2 >= 0 && options.beta2 < 1 && options.eps >= 0)
      << "invalid Adam options";
}

template <typename T>
void Adam<T>::Step(std::span<T> params, std::span<const T> grads) {
  Update<false>(params, grads);
}

template <typename T>
bool Adam<T>::TryStep(std::span<T> params, std::span<const T> grads) {
  DFC_CHECK(!pending_) << "Adam::TryStep with a step still pending: Commit or Undo it first";
  saved_step_ = step_;
  pending_ = true;
  return Update<true>(params, grads);
}

template <typename T>
void Adam<T>::Undo(std::span<T> params) {
  if (!pending_) return;
  DFC_CHECK(params.size() == m_.size())
      << "Adam::Undo given " << params.size() << " parameters, sized for " << m_.size();
  const std::size_t bytes = m_.size() * sizeof(T);
  std::memcpy(params.data(), saved_params_.data(), bytes);
  std::memcpy(m_.data(), saved_m_.data(), bytes);
  std::memcpy(v_.data(), saved_v_.data(), bytes);
  step_ = saved_step_;
  pending_ = false;
}

template <typename T>
template <bool kSave>
bool Adam<T>::Update(std::span<T> params, std::span<const T> grads) {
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
  T* sp = saved_params_.data();
  T* sm = saved_m_.data();
  T* sv = saved_v_.data();
  const long n = static_cast<long>(m_.size());
  // Chunks may run on several threads; a non-finite one only ever sets the flag.
  std::atomic<bool> finite{true};
  if constexpr (std::is_same_v<T, float>) {
    // The active kernel set's copy of the loop below (elementwise.h): the same arithmetic.
    const AdamScalars s{b1, b2, one_minus_b1, one_minus_b2, step_size, inv_sqrt_c2, eps};
    ForEachElementChunk(n, [&](long begin, long end) {
      if constexpr (kSave) {
        if (!AdamUpdateSaving(begin, end, p, g, m, v, s, AdamSaved{sp, sm, sv})) {
          finite.store(false, std::memory_order_relaxed);
        }
      } else {
        AdamUpdate(begin, end, p, g, m, v, s);
      }
    });
    return finite.load(std::memory_order_relaxed);
  }
  ForEachElementChunk(n, [&](long begin, long end) {
    T check = 0;  // v * 0: 0 for a finite v, NaN otherwise (see elementwise_simd.h)
#pragma omp simd reduction(+ : check)
    for (long i = begin; i < end; ++i) {
      if constexpr (kSave) {
        sp[i] = p[i];
        sm[i] = m[i];
        sv[i] = v[i];
      }
      m[i] = b1 * m[i] + one_minus_b1 * g[i];
      v[i] = b2 * v[i] + one_minus_b2 * g[i] * g[i];
      p[i] -= step_size * m[i] / (std::sqrt(v[i]) * inv_sqrt_c2 + eps);
      if constexpr (kSave) check += v[i] * T(0);
    }
    if (!(check == T(0))) finite.store(false, std::memory_order_relaxed);
  });
  return finite.load(std::memory_order_relaxed);
}

template class Adam<float>;
template class Adam<double>;

}  // namespace dfc::nn
