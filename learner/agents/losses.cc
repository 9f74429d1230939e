#include "learner/agents/losses.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <type_traits>

#include "common/nn/elementwise.h"
#include "common/parallel.h"

namespace dfc::learner {

template <typename T>
double MseLoss(const T* pred, const T* target, long n, T* grad) {
  double sum = 0;
  const T scale = T(2) / static_cast<T>(n);
  for (long i = 0; i < n; ++i) {
    const T d = pred[i] - target[i];
    sum += static_cast<double>(d) * d;
    grad[i] = scale * d;
  }
  return sum / static_cast<double>(n);
}

template <typename T>
double QuantileHuberLoss(const T* pred, const T* target, int batch, int m, double kappa, bool sort,
                         int* order, T* grad) {
  const T k = static_cast<T>(kappa);
  const T norm = T(1) / (static_cast<T>(m) * m * batch);
  double total = 0;
  // Transitions are independent: spread them over threads; each writes only its own rows, and the
  // loss is summed per transition first, then over transitions in order (deterministic).
  constexpr int kMaxThreads = 64;
  double partial[kMaxThreads] = {};
  MaybeParallelFor(kMaxThreads, batch * m * m >= (1 << 16), [&](long slot) {
    const int begin = static_cast<int>(static_cast<long>(batch) * slot / kMaxThreads);
    const int end = static_cast<int>(static_cast<long>(batch) * (slot + 1) / kMaxThreads);
    double sum = 0;
    for (int b = begin; b < end; ++b) {
      const T* p = pred + static_cast<long>(b) * m;
      const T* t = target + static_cast<long>(b) * m;
      int* ord = order + static_cast<long>(b) * m;
      T* g = grad + static_cast<long>(b) * m;
      std::iota(ord, ord + m, 0);
      if (sort) std::sort(ord, ord + m, [p](int x, int y) { return p[x] < p[y]; });
      for (int i = 0; i < m; ++i) {
        const T tau = (T(2) * i + T(1)) / (T(2) * m);  // (2i - 1) / 2M for 1-based i
        const T zi = p[ord[i]];
        if constexpr (std::is_same_v<T, float>) {
          // The active kernel set's copy of the loop below (common/nn/elementwise.h).
          float gi;
          sum += static_cast<double>(nn::QuantileHuberRow(t, m, zi, tau, k, &gi));
          g[ord[i]] = gi * norm;
          continue;
        }
        // Over the M targets in vector lanes (the sums in lane order, the same for any thread
        // count): this loop is B M^2 pairs, as costly as the critic's forward when scalar.
        T gi = 0, row = 0;
#pragma omp simd reduction(+ : gi, row)
        for (int j = 0; j < m; ++j) {
          const T u = t[j] - zi;
          const T weight = u < T(0) ? T(1) - tau : tau;  // |tau - 1{u < 0}|
          const T au = std::abs(u);
          const T huber = au <= k ? T(0.5) * u * u : k * (au - T(0.5) * k);
          const T dhuber = au <= k ? u : (u > 0 ? k : -k);  // dH/du
          row += weight * huber;
          gi -= weight * dhuber;  // du/dz_i = -1
        }
        sum += static_cast<double>(row);
        g[ord[i]] = gi * norm;
      }
    }
    partial[slot] = sum;
  });
  for (double s : partial) total += s;
  return total / (static_cast<double>(m) * m * batch);
}

template double MseLoss<float>(const float*, const float*, long, float*);
template double MseLoss<double>(const double*, const double*, long, double*);
template double QuantileHuberLoss<float>(const float*, const float*, int, int, double, bool, int*,
                                         float*);
template double QuantileHuberLoss<double>(const double*, const double*, int, int, double, bool,
                                          int*, double*);

}  // namespace dfc::learner
