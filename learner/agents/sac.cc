#include "learner/agents/sac.h"

#include <algorithm>
#include <cmath>

#include "learner/agents/failed_step.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/state.h"

namespace dfc::learner {
namespace {

// The actor: s -> [mu | log_std].
nn::MlpSpec ActorSpec(const AgentOptions& o) {
  return {.input_dim = o.obs_dim,
          .hidden = o.hidden,
          .output_dim = 2 * o.action_dim,
          .layer_norm = o.actor_layer_norm};
}

// SAC and the critics take the minimum over the twins.
AgentOptions CriticOptions(AgentOptions o) {
  o.q_agg_min = true;
  return o;
}

}  // namespace

template <typename T>
SacAgent<T>::SacAgent(const AgentOptions& o)
    : o_(o),
      rng_(o.seed),
      rng_at_step_(o.seed),
      actor_(ActorSpec(o), o.seed + 1),
      actor_adam_(actor_.params().size(), nn::AdamOptions{.learning_rate = o.actor_lr}),
      actor_ws_(actor_.MakeWorkspace(o.batch_size)),
      actor_infer_ws_(actor_.MakeInferenceWorkspace(o.batch_size)),
      critics_(CriticOptions(o)),
      log_alpha_(1),
      log_alpha_grad_(1),
      alpha_adam_(1, nn::AdamOptions{.learning_rate = o.actor_lr}) {
  // The last layer at variance scale 0.01 of Glorot's: its uniform limit times 0.1.
  const nn::Linear<T>& last = actor_.output_linear();
  T* kernel = actor_.params().data() + last.w;
  for (std::size_t i = 0; i < static_cast<std::size_t>(last.in) * last.out; ++i) {
    kernel[i] *= T(0.1);
  }
  log_alpha_[0] = T(0);  // alpha 1
  const std::size_t b = o.batch_size, a = o.action_dim;
  for (auto* buf : {&head_, &next_head_, &dl_dhead_}) *buf = AlignedBuffer<T>(b * 2 * a);
  for (auto* buf : {&eps_, &pre_, &action_, &next_eps_, &next_pre_, &next_action_}) {
    *buf = AlignedBuffer<T>(b * a);
  }
  for (auto* buf : {&log_prob_, &next_log_prob_, &bonus_, &dl_dlogp_, &q_}) {
    *buf = AlignedBuffer<T>(b);
  }
}

template <typename T>
void SacAgent<T>::FillNormal(T* out, std::size_t n) {
  learner::FillNormal(rng_, out, static_cast<long>(n));
}

template <typename T>
double SacAgent<T>::CriticLoss(const BatchView<T>& batch, const T* next_eps) {
  const int B = o_.batch_size, A = o_.action_dim;
  actor_.Infer(batch.next_observations, B, next_head_.data(), actor_infer_ws_);
  nn::TanhGaussian<T>::Sample(next_head_.data(), next_eps, B, A, next_action_.data(),
                              next_pre_.data(), next_log_prob_.data());
  const T alpha = static_cast<T>(this->alpha());
  for (int i = 0; i < B; ++i) bonus_[i] = -alpha * next_log_prob_[i];
  double q_mean = 0;
  return critics_.Gradients(batch, next_action_.data(), &q_mean, bonus_.data());
}

template <typename T>
double SacAgent<T>::ActorLoss(const BatchView<T>& batch, const T* eps) {
  const int B = o_.batch_size, A = o_.action_dim;
  actor_.Infer(batch.observations, B, head_.data(), actor_infer_ws_);
  nn::TanhGaussian<T>::Sample(head_.data(), eps, B, A, action_.data(), pre_.data(),
                              log_prob_.data());
  const double q = critics_.QMinTermGradient(batch.observations, action_.data());
  double logp = 0;
  for (int i = 0; i < B; ++i) logp += log_prob_[i] / B;
  return alpha() * logp - q;
}

template <typename T>
Status SacAgent<T>::ComputeGradients(const BatchView<T>& batch, StepMetrics& metrics,
                                     const T* next_eps, const T* eps) {
  Losses(batch, metrics, next_eps, eps);
  return AllMetricsFinite(metrics);
}

template <typename T>
void SacAgent<T>::Losses(const BatchView<T>& batch, StepMetrics& metrics, const T* next_eps,
                         const T* eps) {
  DFC_CHECK(batch.rows == o_.batch_size)
      << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
  metrics.clear();
  const int B = o_.batch_size, A = o_.action_dim;
  const std::size_t n = static_cast<std::size_t>(B) * A;
  if (next_eps == nullptr) {
    FillNormal(next_eps_.data(), n);
    next_eps = next_eps_.data();
  }
  if (eps == nullptr) {
    FillNormal(eps_.data(), n);
    eps = eps_.data();
  }
  // Critics: y from the target twins' minimum and the entropy bonus of a' ~ pi(s').
  const double critic_loss = CriticLoss(batch, next_eps);
  metrics.emplace_back("critic_loss", critic_loss);

  // Actor, through the frozen (pre-update) critics: dL/da from the smaller twin per row,
  // dL/dlog pi = alpha / B.
  // The forward's output lives in actor_ws_ until its Backward below.
  const T* head = actor_.Forward(batch.observations, B, actor_ws_);
  nn::TanhGaussian<T>::Sample(head, eps, B, A, action_.data(), pre_.data(), log_prob_.data());
  const double q_pi = critics_.QMinTermGradient(batch.observations, action_.data());
  const T alpha = static_cast<T>(this->alpha());
  double mean_logp = 0;
  for (int i = 0; i < B; ++i) {
    mean_logp += log_prob_[i] / B;
    dl_dlogp_[i] = alpha / static_cast<T>(B);
  }
  nn::TanhGaussian<T>::Backward(head, eps, action_.data(), critics_.dq_da(), dl_dlogp_.data(), B, A,
                                dl_dhead_.data());
  actor_.ZeroGrad();
  actor_.Backward(dl_dhead_.data(), actor_ws_, nullptr);
  metrics.emplace_back("actor_loss", alpha * mean_logp - q_pi);

  // Temperature, on the actor's log-probabilities held fixed.
  nn::Temperature t;
  t.log_alpha = static_cast<double>(log_alpha_[0]);
  double d_log_alpha = 0;
  const double alpha_loss = t.Loss(log_prob_.data(), B, target_entropy(), &d_log_alpha);
  log_alpha_grad_[0] = static_cast<T>(d_log_alpha);
  metrics.emplace_back("alpha_loss", alpha_loss);
  metrics.emplace_back("alpha", this->alpha());
  metrics.emplace_back("entropy", -mean_logp);
  metrics.emplace_back("q_pi", q_pi);
}

template <typename T>
Status SacAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  rng_at_step_ = rng_;
  Losses(batch, metrics, nullptr, nullptr);
  for (auto& metric : metrics) {
    if (!CheckedFinite(fault_, metric)) return UndoStep(NonFiniteLossError(metric));
  }
  // Every gradient is from the pre-update parameters; each part's step is undoable until the
  // commit below (failed_step.h).
  if (const char* network = TryPartStep<T>(fault_, "critic_loss", critics_)) {
    return UndoStep(NonFiniteGradientError("critic_loss", network));
  }
  if (fault_.Hits("actor_loss", /*on_gradient=*/true)) {
    actor_.grads()[actor_.grads().size() / 2] = static_cast<T>(fault_.value);
  }
  if (!actor_adam_.TryStep(actor_.params(), actor_.grads())) {
    return UndoStep(NonFiniteGradientError("actor_loss", "actor/gaussian"));
  }
  if (fault_.Hits("alpha_loss", /*on_gradient=*/true)) {
    log_alpha_grad_[0] = static_cast<T>(fault_.value);
  }
  if (!alpha_adam_.TryStep(std::span<T>(log_alpha_.data(), 1),
                           std::span<const T>(log_alpha_grad_.data(), 1))) {
    return UndoStep(NonFiniteGradientError("alpha_loss", "temperature/log_alpha"));
  }
  critics_.CommitStep();
  actor_adam_.Commit();
  alpha_adam_.Commit();
  critics_.UpdateTargets();  // the EMA only after the commit
  return Status::Ok();
}

template <typename T>
Status SacAgent<T>::UndoStep(std::string error) {
  critics_.UndoStep();
  actor_adam_.Undo(actor_.params());
  alpha_adam_.Undo(std::span<T>(log_alpha_.data(), 1));
  rng_ = rng_at_step_;
  return Status::Error(std::move(error));
}

template <typename T>
void SacAgent<T>::Act(const T* obs, int rows, T* actions) {
  DFC_CHECK(rows <= o_.batch_size) << rows << " rows for an agent of batch " << o_.batch_size;
  const int A = o_.action_dim;
  actor_.Infer(obs, rows, head_.data(), actor_infer_ws_);
  FillNormal(eps_.data(), static_cast<std::size_t>(rows) * A);
  nn::TanhGaussian<T>::Sample(head_.data(), eps_.data(), rows, A, actions, pre_.data(),
                              log_prob_.data());
}

template <typename T>
std::vector<StateTensorT<T>> SacAgent<T>::State() {
  std::vector<StateTensorT<T>> out;
  critics_.AppendState(out);
  AppendNetworkState(out, "actor/gaussian", actor_, actor_adam_);
  out.push_back({"temperature/log_alpha", log_alpha_.data(), 1});
  out.push_back({"temperature/adam_m", alpha_adam_.first_moment().data(), 1});
  out.push_back({"temperature/adam_v", alpha_adam_.second_moment().data(), 1});
  return out;
}

template <typename T>
std::vector<std::pair<std::string, std::int64_t*>> SacAgent<T>::Counters() {
  std::vector<std::pair<std::string, std::int64_t*>> out;
  critics_.AppendCounters(out);
  out.emplace_back("actor/gaussian/adam_step", actor_adam_.mutable_step());
  out.emplace_back("temperature/adam_step", alpha_adam_.mutable_step());
  return out;
}

template <typename T>
double SacAgent<T>::MacsPerStep() const {
  // The actor at s' (inference) and at s (forward and backward: 3x), the critics' phases.
  return o_.batch_size * actor_.MacsPerRow() * (1 + 3) + critics_.MacsPerStep();
}

template <typename T>
ReturnDistribution SacAgent<T>::Inspect(const T* obs, const T* action) {
  critics_.QValues(obs, action, 1, q_.data());
  ReturnDistribution d;
  d.main_mean = static_cast<double>(q_[0]);
  return d;
}

template class SacAgent<float>;
template class SacAgent<double>;

}  // namespace dfc::learner
