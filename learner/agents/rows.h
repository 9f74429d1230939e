// Row arithmetic shared by the agents: critic inputs are [s | a | extra...] rows, often `reps` rows
// per transition (the M return samples of DFC / FC / DC); the actor's dQ/da is the sum of the
// action columns of the critic's input gradient over those rows; and the distributional Bellman
// samples are formed the same way by every distributional agent.
#pragma once

#include <cstring>

namespace dfc::learner {

// Rows (b, j), j < reps, of a `width`-wide buffer get [s_b | a_b] in their first s + a columns;
// the other columns are left to the caller.
template <typename T>
void PutCondition(const T* obs, const T* actions, int batch, int reps, int s, int a, int width,
                  T* input) {
  for (int b = 0; b < batch; ++b) {
    for (int j = 0; j < reps; ++j) {
      T* row = input + (static_cast<long>(b) * reps + j) * width;
      std::memcpy(row, obs + static_cast<long>(b) * s, sizeof(T) * s);
      std::memcpy(row + s, actions + static_cast<long>(b) * a, sizeof(T) * a);
    }
  }
}

// dq_da[b, :] += sum over the reps rows of transition b of columns [s, s + a) of grad_input.
template <typename T>
void SumActionColumns(const T* grad_input, int batch, int reps, int width, int s, int a, T* dq_da) {
  for (int b = 0; b < batch; ++b) {
    for (int j = 0; j < reps; ++j) {
      const T* row = grad_input + (static_cast<long>(b) * reps + j) * width + s;
      for (int d = 0; d < a; ++d) dq_da[b * a + d] += row[d];
    }
  }
}

// The mean over B transitions of their sample means Q_b = (1/m) sum_j z_bj (B x m row-major),
// and mean_b |Q_b| in *abs_mean: the actor's Q and normalize_q_loss's scale for the
// distributional agents.
template <typename T>
double MeanOfTransitionMeans(const T* z, int batch, int m, double* abs_mean) {
  double q = 0;
  *abs_mean = 0;
  for (int b = 0; b < batch; ++b) {
    double q_b = 0;
    for (int j = 0; j < m; ++j) q_b += z[static_cast<long>(b) * m + j] / m;
    q += q_b / batch;
    *abs_mean += (q_b < 0 ? -q_b : q_b) / batch;
  }
  return q;
}

// Distributional Bellman samples z~_bj = r_b + gamma * mask_b * z'_bj for B transitions with M
// next-state return samples each (B x M row-major). Returns their mean.
template <typename T>
double BellmanTargets(const T* rewards, const T* masks, const T* z_next, int batch, int m,
                      double discount, T* z_tilde) {
  const T gamma = static_cast<T>(discount);
  double mean = 0;
  const long bm = static_cast<long>(batch) * m;
  for (int b = 0; b < batch; ++b) {
    for (int j = 0; j < m; ++j) {
      const long k = static_cast<long>(b) * m + j;
      z_tilde[k] = rewards[b] + gamma * masks[b] * z_next[k];
      mean += z_tilde[k] / bm;
    }
  }
  return mean;
}

}  // namespace dfc::learner
