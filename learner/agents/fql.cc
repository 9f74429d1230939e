#include "learner/agents/fql.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>

#include "common/nn/polyak.h"
#include "common/parallel.h"
#include "learner/agents/rows.h"
#include "learner/agents/state.h"
#include "learner/agents/losses.h"

namespace dfc::learner {
namespace {

nn::MlpSpec CriticSpec(const AgentOptions& o) {
  return {.input_dim = o.obs_dim + o.action_dim,
          .hidden = o.hidden,
          .output_dim = 1,
          .layer_norm = o.critic_layer_norm};
}

}  // namespace

template <typename T>
FqlAgent<T>::FqlAgent(const AgentOptions& o) : o_(o), rng_(o.seed), actor_(o, o.seed) {
  DFC_CHECK(o.num_critics >= 1) << "FQL needs at least one critic";
  for (int k = 0; k < o.num_critics; ++k) {
    critics_.emplace_back(CriticSpec(o), o.seed + 11 + k);
    targets_.emplace_back(CriticSpec(o), o.seed + 11 + k);  // same seed: an exact copy
    critic_adams_.emplace_back(critics_.back().params().size(),
                               nn::AdamOptions{.learning_rate = o.critic_lr});
    critic_ws_.push_back(critics_.back().MakeWorkspace(o.batch_size));
  }
  infer_ws_ = critics_[0].MakeInferenceWorkspace(o.batch_size);
  const std::size_t b = o.batch_size, s = o.obs_dim, a = o.action_dim;
  sa_ = AlignedBuffer<T>(b * (s + a));
  next_sa_ = AlignedBuffer<T>(b * (s + a));
  next_eps_input_ = AlignedBuffer<T>(b * (s + a));
  next_action_ = AlignedBuffer<T>(b * a);
  q_target_ = AlignedBuffer<T>(b);
  y_ = AlignedBuffer<T>(b);
  q_grad_ = AlignedBuffer<T>(b);
  pi_sa_ = AlignedBuffer<T>(b * (s + a));
  dq_dinput_ = AlignedBuffer<T>(b * (s + a));
  dq_da_ = AlignedBuffer<T>(b * a);
  q_pi_ = AlignedBuffer<T>(b);
  ones_ = AlignedBuffer<T>(b);
}

template <typename T>
Status FqlAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  DFC_RETURN_IF_ERROR(ComputeGradients(batch, metrics));
  for (int k = 0; k < o_.num_critics; ++k) {
    critic_adams_[k].Step(critics_[k].params(), critics_[k].grads());
    nn::PolyakUpdate<T>(critics_[k].params(), targets_[k].params(), static_cast<T>(o_.target_tau));
  }
  actor_.AdamStep();
  return Status::Ok();
}

template <typename T>
Status FqlAgent<T>::ComputeGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  DFC_CHECK(batch.rows == o_.batch_size)
      << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim;
  // Two streams drawn from the agent's: the critic half and the actor half below may run at once,
  // and each must see the same numbers whichever runs first.
  Rng critic_rng = rng_.Split();
  Rng actor_rng = rng_.Split();

  // The one-step policy's action a_pi = clip(mu(s, eps)), which the critic half's Q term needs.
  actor_.DrawDistillNoise(batch.observations, actor_rng);
  const T* a_pi = actor_.ForwardOneStep(batch.observations);

  double critic_loss = 0, q_mean = 0, q_pi_mean = 0, q_abs_mean = 0, bc_loss = 0, distill = 0;
  T q_scale = T(1.0);
  std::atomic<bool> dq_ready{false};  // the critic half's dQ/da (scaled) is complete
  auto critic_half = [&] {
    // First the actor's Q term through the frozen (pre-update) critics, dQ/da at a_pi, which the
    // actor half's last part waits for; it reads the critics' parameters only, not their
    // gradients, so it may come before the critic loss.
    PutCondition(batch.observations, a_pi, B, 1, s, a, s + a, pi_sa_.data());
    std::fill_n(dq_da_.data(), static_cast<long>(B) * a, T(0.0));
    std::fill_n(q_pi_.data(), B, T(0.0));
    for (int k = 0; k < o_.num_critics; ++k) {
      const T* q = critics_[k].Forward(pi_sa_.data(), B, critic_ws_[k]);
      for (int i = 0; i < B; ++i) {
        q_pi_mean += q[i] / (B * o_.num_critics);
        q_pi_[i] += q[i] / static_cast<T>(o_.num_critics);  // the ensemble mean Q(s_i, a_pi)
      }
      // d(-mean_b mean_k Q)/dQ_k = -1 / (B K).
      std::fill_n(ones_.data(), B, T(-1.0) / static_cast<T>(B * o_.num_critics));
      critics_[k].Backward(ones_.data(), critic_ws_[k], dq_dinput_.data(),
                           nn::GradMode::kInputOnly);
      SumActionColumns(dq_dinput_.data(), B, 1, s + a, s, a, dq_da_.data());
    }
    // FQL's lam = stop_grad(1 / mean_b |Q_b|), Q_b the ensemble mean the actor maximises.
    for (int i = 0; i < B; ++i) q_abs_mean += std::abs(q_pi_[i]) / B;
    q_scale = o_.normalize_q_loss ? static_cast<T>(1.0 / std::max(q_abs_mean, 1e-6)) : T(1.0);
    if (q_scale != T(1.0)) {
      for (long i = 0; i < static_cast<long>(B) * a; ++i) dq_da_[i] *= q_scale;
    }
    dq_ready.store(true, std::memory_order_release);

    // Critic target: y = r + gamma * mask * agg_k Qtarget_k(s', clip(mu(s', eps'))).
    actor_.Act(batch.next_observations, B, next_action_.data(), critic_rng);
    PutCondition(batch.next_observations, next_action_.data(), B, 1, s, a, s + a, next_sa_.data());
    for (int i = 0; i < B; ++i) y_[i] = o_.q_agg_min ? INFINITY : T(0.0);
    for (auto& target : targets_) {
      target.Infer(next_sa_.data(), B, q_target_.data(), infer_ws_);
      for (int i = 0; i < B; ++i) {
        y_[i] =
            o_.q_agg_min ? std::min(y_[i], q_target_[i]) : y_[i] + q_target_[i] / o_.num_critics;
      }
    }
    const T gamma = static_cast<T>(o_.discount);
    for (int i = 0; i < B; ++i) y_[i] = batch.rewards[i] + gamma * batch.masks[i] * y_[i];

    // Critic loss: the mean of the members' MSEs.
    PutCondition(batch.observations, batch.actions, B, 1, s, a, s + a, sa_.data());
    for (int k = 0; k < o_.num_critics; ++k) {
      const T* q = critics_[k].Forward(sa_.data(), B, critic_ws_[k]);
      critic_loss += MseLoss(q, y_.data(), B, q_grad_.data()) / o_.num_critics;
      for (int i = 0; i < B; ++i) {
        q_mean += q[i] / (B * o_.num_critics);
        q_grad_[i] /= static_cast<T>(o_.num_critics);
      }
      critics_[k].ZeroGrad();
      critics_[k].Backward(q_grad_.data(), critic_ws_[k], nullptr);
    }
  };
  auto actor_half = [&] {
    // BC flow loss and the distillation target: the actor's networks only; then the one-step
    // policy's backward, once the critic half has dQ/da (ready long before: it is that half's
    // first part, and that half runs first when the two run one after the other).
    bc_loss = actor_.ComputeBcFlowGrad(batch.observations, batch.actions, actor_rng);
    actor_.IntegrateDistillTarget();
    while (!dq_ready.load(std::memory_order_acquire)) std::this_thread::yield();
    distill = actor_.BackwardOneStep(dq_da_.data());
  };
  RunSideBySide(critic_half, actor_half);
  const double actor_loss = bc_loss + o_.alpha * distill - q_scale * q_pi_mean;

  metrics.clear();
  metrics.emplace_back("critic_loss", critic_loss);
  metrics.emplace_back("actor_loss", actor_loss);
  metrics.emplace_back("bc_flow_loss", bc_loss);
  metrics.emplace_back("distill_loss", distill);
  metrics.emplace_back("q_mean", q_mean);
  metrics.emplace_back("q_pi_mean", q_pi_mean);
  for (const auto& [name, value] : metrics) {
    if (!std::isfinite(value)) {
      return Status::Error(std::string("non-finite ") + name + " (" + std::to_string(value) +
                           "); the step was abandoned before any update");
    }
  }
  return Status::Ok();
}

template <typename T>
void FqlAgent<T>::Act(const T* obs, int rows, T* actions) {
  actor_.Act(obs, rows, actions, rng_);
}

template <typename T>
void FqlAgent<T>::QValues(const T* obs, const T* actions, int rows, T* q) {
  PutCondition(obs, actions, rows, 1, o_.obs_dim, o_.action_dim, o_.obs_dim + o_.action_dim,
               sa_.data());
  std::fill_n(q, rows, T(0.0));
  for (auto& critic : critics_) {
    critic.Infer(sa_.data(), rows, q_target_.data(), infer_ws_);
    for (int i = 0; i < rows; ++i) q[i] += q_target_[i] / o_.num_critics;
  }
}

template <typename T>
std::vector<StateTensorT<T>> FqlAgent<T>::State() {
  std::vector<StateTensorT<T>> out;
  for (int k = 0; k < o_.num_critics; ++k) {
    AppendNetworkState(out, "critic" + std::to_string(k), critics_[k], critic_adams_[k],
                       &targets_[k]);
  }
  actor_.AppendState(out);
  return out;
}

template <typename T>
std::vector<std::pair<std::string, std::int64_t*>> FqlAgent<T>::Counters() {
  std::vector<std::pair<std::string, std::int64_t*>> out;
  for (int k = 0; k < o_.num_critics; ++k) {
    out.emplace_back("critic" + std::to_string(k) + "/adam_step", critic_adams_[k].mutable_step());
  }
  actor_.AppendCounters(out);
  return out;
}

template <typename T>
void FqlAgent<T>::AppendTrace(TraceParts<T>& out) {
  for (int k = 0; k < o_.num_critics; ++k) {
    out.nets.push_back(
        {"critic" + std::to_string(k), &critics_[k], &critic_adams_[k], &targets_[k]});
  }
  actor_.AppendTrace(out);
}

template <typename T>
double FqlAgent<T>::MacsPerStep() const {
  // Per batch row: the next action (one-step forward), and per critic member its target forward,
  // its training forward + backward (3x) and the actor's Q term (forward + input-only backward,
  // 2x); plus the actor's own networks.
  const double q = critics_[0].MacsPerRow();
  return o_.batch_size * (actor_.OneStepMacsPerRow() + q * o_.num_critics * (1 + 3 + 2)) +
         actor_.MacsPerStep();
}

template class FqlAgent<float>;
template class FqlAgent<double>;

}  // namespace dfc::learner
