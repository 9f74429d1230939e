#include "learner/agents/critic_ensemble.h"

#include <algorithm>
#include <cmath>

#include "common/nn/polyak.h"
#include "learner/agents/losses.h"
#include "learner/agents/rows.h"
#include "learner/agents/state.h"

namespace dfc::learner {

template <typename T>
CriticEnsemble<T>::CriticEnsemble(const AgentOptions& o) : o_(o) {
  DFC_CHECK(o.num_critics >= 1) << "FQL needs at least one critic";
  for (int k = 0; k < o.num_critics; ++k) {
    critics_.emplace_back(CriticMlpSpec(o, 0, 1), o.seed + 11 + k);
    targets_.emplace_back(CriticMlpSpec(o, 0, 1), o.seed + 11 + k);  // same seed: an exact copy
    adams_.emplace_back(critics_.back().params().size(),
                        nn::AdamOptions{.learning_rate = o.critic_lr});
    ws_.push_back(critics_.back().MakeWorkspace(o.batch_size));
    names_.push_back("critic" + std::to_string(k));
  }
  infer_ws_ = critics_[0].MakeInferenceWorkspace(o.batch_size);
  const std::size_t b = o.batch_size, s = o.obs_dim, a = o.action_dim;
  sa_ = AlignedBuffer<T>(b * (s + a));
  next_sa_ = AlignedBuffer<T>(b * (s + a));
  q_target_ = AlignedBuffer<T>(b);
  y_ = AlignedBuffer<T>(b);
  q_grad_ = AlignedBuffer<T>(b);
  pi_sa_ = AlignedBuffer<T>(b * (s + a));
  dq_dinput_ = AlignedBuffer<T>(b * (s + a));
  dq_da_ = AlignedBuffer<T>(b * a);
  q_pi_ = AlignedBuffer<T>(b);
  ones_ = AlignedBuffer<T>(b);
  argmin_ = AlignedBuffer<int>(b);
}

template <typename T>
double CriticEnsemble<T>::QMinTermGradient(const T* obs, const T* a_pi) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, K = o_.num_critics;
  PutCondition(obs, a_pi, B, 1, s, a, s + a, pi_sa_.data());
  std::fill_n(dq_da_.data(), static_cast<long>(B) * a, T(0.0));
  for (int i = 0; i < B; ++i) q_pi_[i] = INFINITY;
  for (int k = 0; k < K; ++k) {
    const T* q = critics_[k].Forward(pi_sa_.data(), B, ws_[k]);  // cached for Backward below
    for (int i = 0; i < B; ++i) {
      if (q[i] < q_pi_[i]) q_pi_[i] = q[i], argmin_[i] = k;
    }
  }
  double mean = 0;
  for (int i = 0; i < B; ++i) mean += q_pi_[i] / B;
  for (int k = 0; k < K; ++k) {
    // d(-mean_b min_k Q)/dQ_k: -1/B on the rows where member k is the smallest.
    for (int i = 0; i < B; ++i) ones_[i] = argmin_[i] == k ? T(-1.0) / static_cast<T>(B) : T(0);
    critics_[k].Backward(ones_.data(), ws_[k], dq_dinput_.data(), nn::GradMode::kInputOnly);
    SumActionColumns(dq_dinput_.data(), B, 1, s + a, s, a, dq_da_.data());
  }
  return mean;
}

template <typename T>
double CriticEnsemble<T>::QTermGradient(const T* obs, const T* a_pi, T* q_scale) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, K = o_.num_critics;
  PutCondition(obs, a_pi, B, 1, s, a, s + a, pi_sa_.data());
  std::fill_n(dq_da_.data(), static_cast<long>(B) * a, T(0.0));
  std::fill_n(q_pi_.data(), B, T(0.0));
  double q_pi_mean = 0, q_abs_mean = 0;
  for (int k = 0; k < K; ++k) {
    const T* q = critics_[k].Forward(pi_sa_.data(), B, ws_[k]);
    for (int i = 0; i < B; ++i) {
      q_pi_mean += q[i] / (B * K);
      q_pi_[i] += q[i] / static_cast<T>(K);  // the ensemble mean Q(s_i, a_pi)
    }
    // d(-mean_b mean_k Q)/dQ_k = -1 / (B K).
    std::fill_n(ones_.data(), B, T(-1.0) / static_cast<T>(B * K));
    critics_[k].Backward(ones_.data(), ws_[k], dq_dinput_.data(), nn::GradMode::kInputOnly);
    SumActionColumns(dq_dinput_.data(), B, 1, s + a, s, a, dq_da_.data());
  }
  // FQL's lam = stop_grad(1 / mean_b |Q_b|), Q_b the ensemble mean the actor maximises.
  for (int i = 0; i < B; ++i) q_abs_mean += std::abs(q_pi_[i]) / B;
  *q_scale = o_.normalize_q_loss ? static_cast<T>(1.0 / std::max(q_abs_mean, 1e-6)) : T(1.0);
  if (*q_scale != T(1.0)) {
    for (long i = 0; i < static_cast<long>(B) * a; ++i) dq_da_[i] *= *q_scale;
  }
  return q_pi_mean;
}

template <typename T>
double CriticEnsemble<T>::Gradients(const BatchView<T>& batch, const T* next_action, double* q_mean,
                                    const T* next_bonus) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, K = o_.num_critics;
  // Critic target: y = r + gamma * mask * agg_k Qtarget_k(s', a').
  PutCondition(batch.next_observations, next_action, B, 1, s, a, s + a, next_sa_.data());
  for (int i = 0; i < B; ++i) y_[i] = o_.q_agg_min ? INFINITY : T(0.0);
  for (auto& target : targets_) {
    target.Infer(next_sa_.data(), B, q_target_.data(), infer_ws_);
    for (int i = 0; i < B; ++i) {
      y_[i] = o_.q_agg_min ? std::min(y_[i], q_target_[i]) : y_[i] + q_target_[i] / K;
    }
  }
  const T gamma = static_cast<T>(o_.discount);
  if (next_bonus != nullptr) {
    for (int i = 0; i < B; ++i) y_[i] += next_bonus[i];
  }
  for (int i = 0; i < B; ++i) y_[i] = batch.rewards[i] + gamma * batch.masks[i] * y_[i];
  // Critic loss: the mean of the members' MSEs.
  PutCondition(batch.observations, batch.actions, B, 1, s, a, s + a, sa_.data());
  double loss = 0;
  *q_mean = 0;
  for (int k = 0; k < K; ++k) {
    const T* q = critics_[k].Forward(sa_.data(), B, ws_[k]);
    loss += MseLoss(q, y_.data(), B, q_grad_.data()) / K;
    for (int i = 0; i < B; ++i) {
      *q_mean += q[i] / (B * K);
      q_grad_[i] /= static_cast<T>(K);
    }
    critics_[k].ZeroGrad();
    critics_[k].Backward(q_grad_.data(), ws_[k], nullptr);
  }
  return loss;
}

template <typename T>
const char* CriticEnsemble<T>::TryAdamStep() {
  for (int k = 0; k < o_.num_critics; ++k) {
    if (!adams_[k].TryStep(critics_[k].params(), critics_[k].grads())) return names_[k].c_str();
  }
  return nullptr;
}

template <typename T>
void CriticEnsemble<T>::UndoStep() {
  for (int k = 0; k < o_.num_critics; ++k) adams_[k].Undo(critics_[k].params());
}

template <typename T>
void CriticEnsemble<T>::CommitStep() {
  for (auto& adam : adams_) adam.Commit();
}

template <typename T>
void CriticEnsemble<T>::UpdateTargets() {
  for (int k = 0; k < o_.num_critics; ++k) {
    nn::PolyakUpdate<T>(critics_[k].params(), targets_[k].params(), static_cast<T>(o_.target_tau));
  }
}

template <typename T>
void CriticEnsemble<T>::PoisonGradientForTesting(T value) {
  auto grads = critics_.back().grads();
  grads[grads.size() / 2] = value;
}

template <typename T>
void CriticEnsemble<T>::QValues(const T* obs, const T* actions, int rows, T* q) {
  PutCondition(obs, actions, rows, 1, o_.obs_dim, o_.action_dim, o_.obs_dim + o_.action_dim,
               sa_.data());
  std::fill_n(q, rows, T(0.0));
  for (auto& critic : critics_) {
    critic.Infer(sa_.data(), rows, q_target_.data(), infer_ws_);
    for (int i = 0; i < rows; ++i) q[i] += q_target_[i] / o_.num_critics;
  }
}

template <typename T>
void CriticEnsemble<T>::AppendState(std::vector<StateTensorT<T>>& out) {
  for (int k = 0; k < o_.num_critics; ++k) {
    AppendNetworkState(out, names_[k], critics_[k], adams_[k], &targets_[k]);
  }
}

template <typename T>
void CriticEnsemble<T>::AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out) {
  for (int k = 0; k < o_.num_critics; ++k) {
    out.emplace_back(names_[k] + "/adam_step", adams_[k].mutable_step());
  }
}

template <typename T>
void CriticEnsemble<T>::AppendTrace(TraceParts<T>& out) {
  for (int k = 0; k < o_.num_critics; ++k) {
    out.nets.push_back({names_[k], &critics_[k], &adams_[k], &targets_[k]});
  }
}

template <typename T>
double CriticEnsemble<T>::MacsPerStep() const {
  return o_.batch_size * critics_[0].MacsPerRow() * o_.num_critics * (1 + 3 + 2);
}

template class CriticEnsemble<float>;
template class CriticEnsemble<double>;

}  // namespace dfc::learner
