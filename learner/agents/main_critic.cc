#include "learner/agents/main_critic.h"

#include <algorithm>
#include <cstring>

#include "common/nn/polyak.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/losses.h"
#include "learner/agents/main_critic_q.h"
#include "learner/agents/rows.h"
#include "learner/agents/state.h"

namespace dfc::learner {

template <typename T>
MainCritic<T>::MainCritic(const AgentOptions& o, bool with_target)
    : o_(o),
      M_(o.num_return_samples),
      BM_(static_cast<long>(o.batch_size) * o.num_return_samples),
      rows_(o.quantile_head ? o.batch_size : static_cast<int>(BM_)),
      with_target_(with_target),
      net_(CriticMlpSpec(o, o.quantile_head ? 0 : 1, o.quantile_head ? o.num_return_samples : 1),
           o.seed + 22),
      adam_(net_.params().size(), {.learning_rate = o.critic_lr}),
      ws_(net_.MakeWorkspace(rows_)) {
  const std::size_t s = o.obs_dim, a = o.action_dim, bm = BM_, b = o.batch_size;
  const std::size_t width = o.quantile_head ? s + a : s + a + 1;
  const std::size_t rows = rows_;
  if (with_target) {
    target_.emplace(
        CriticMlpSpec(o, o.quantile_head ? 0 : 1, o.quantile_head ? o.num_return_samples : 1),
        o.seed + 22);  // same seed: an exact copy
    target_ws_ = target_->MakeInferenceWorkspace(rows_);
    xi_tilde_ = AlignedBuffer<T>(bm);
    target_input_ = AlignedBuffer<T>(rows * width);
    z_next_ = AlignedBuffer<T>(bm);
    z_tilde_ = AlignedBuffer<T>(bm);
  }
  xi_ = AlignedBuffer<T>(bm);
  input_ = AlignedBuffer<T>(rows * width);
  grad_ = AlignedBuffer<T>(bm);
  pi_input_ = AlignedBuffer<T>(rows * width);
  dq_dinput_ = AlignedBuffer<T>(rows * width);
  dq_da_ = AlignedBuffer<T>(b * a);
  q_grad_ = AlignedBuffer<T>(bm);
  order_ = AlignedBuffer<int>(bm);
}

template <typename T>
void MainCritic<T>::Input(const T* obs, const T* actions, const T* xi, int batch, T* input) const {
  const int s = o_.obs_dim, a = o_.action_dim;
  const int reps = o_.quantile_head ? 1 : M_, w = o_.quantile_head ? s + a : s + a + 1;
  PutCondition(obs, actions, batch, reps, s, a, w, input);
  if (o_.quantile_head) return;
  for (long k = 0; k < static_cast<long>(batch) * M_; ++k) input[k * w + s + a] = xi[k];
}

template <typename T>
double MainCritic<T>::BellmanSamples(const BatchView<T>& batch, const T* next_action, Rng& rng) {
  DFC_CHECK(with_target_) << "MainCritic built without its target";
  const int B = o_.batch_size;
  // The head ignores noise; drawing it anyway keeps the RNG stream the same for both readings.
  FillNormal(rng, xi_tilde_.data(), BM_);
  Input(batch.next_observations, next_action, xi_tilde_.data(), B, target_input_.data());
  // Noise: B*M rows of one output; head: B rows of M outputs. Both give B x M row-major samples.
  target_->Infer(target_input_.data(), rows_, z_next_.data(), target_ws_);
  return BellmanTargets(batch.rewards, batch.masks, z_next_.data(), B, M_, o_.discount,
                        z_tilde_.data());
}

template <typename T>
double MainCritic<T>::Gradients(const BatchView<T>& batch, const T* targets, Rng& rng,
                                double* mean) {
  const int B = o_.batch_size;
  FillNormal(rng, xi_.data(), BM_);
  Input(batch.observations, batch.actions, xi_.data(), B, input_.data());
  const T* zq = net_.Forward(input_.data(), rows_, ws_);
  const double loss = QuantileHuberLoss(zq, targets, B, M_, o_.huber_kappa,
                                        /*sort=*/!o_.quantile_head, order_.data(), grad_.data());
  *mean = 0;
  for (long k = 0; k < BM_; ++k) *mean += zq[k] / BM_;
  net_.ZeroGrad();
  net_.Backward(grad_.data(), ws_, nullptr);
  return loss;
}

template <typename T>
void MainCritic<T>::UpdateTarget() {
  DFC_CHECK(with_target_) << "MainCritic built without its target";
  nn::PolyakUpdate<T>(net_.params(), target_->params(), static_cast<T>(o_.target_tau));
}

template <typename T>
double MainCritic<T>::QGradient(const T* obs, const T* a_pi, Rng& /*rng*/, double* q_scale) {
  const int B = o_.batch_size;
  Input(obs, a_pi, xi_.data(), B, pi_input_.data());
  return MainCriticQGradient(net_, ws_, pi_input_.data(), B, M_, o_.quantile_head, o_.obs_dim,
                             o_.action_dim, o_.normalize_q_loss, q_grad_.data(), dq_dinput_.data(),
                             dq_da_.data(), q_scale);
}

template <typename T>
void MainCritic<T>::ReturnSamples(const T* obs, const T* action, Rng& rng, T* sorted) {
  const int rows = o_.quantile_head ? 1 : M_;
  FillNormal(rng, xi_.data(), M_);
  Input(obs, action, xi_.data(), 1, input_.data());
  nn::InferenceWorkspace<T> ws = net_.MakeInferenceWorkspace(rows);  // inspection only
  net_.Infer(input_.data(), rows, sorted, ws);
  std::sort(sorted, sorted + M_);
}

template <typename T>
void MainCritic<T>::AppendState(std::vector<StateTensorT<T>>& out) {
  AppendNetworkState(out, "main_critic", net_, adam_, with_target_ ? &*target_ : nullptr);
}

template <typename T>
void MainCritic<T>::AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out) {
  out.emplace_back("main_critic/adam_step", adam_.mutable_step());
}

template <typename T>
void MainCritic<T>::AppendTrace(TraceParts<T>& out) {
  const int B = o_.batch_size;
  out.nets.push_back({"main_critic", &net_, &adam_, with_target_ ? &*target_ : nullptr});
  if (with_target_) out.draws.push_back(BufferDraw("xi_tilde", xi_tilde_.data(), {B, M_}));
  out.draws.push_back(BufferDraw("xi", xi_.data(), {B, M_}));
}

template <typename T>
double MainCritic<T>::MacsPerStep() const {
  // Forward + backward (3x) and the actor's Q term (forward + input-only backward, 2x) over its
  // rows, and the target's forward when it bootstraps from one.
  return (with_target_ ? 6 : 5) * static_cast<double>(rows_) * net_.MacsPerRow();
}

template class MainCritic<float>;
template class MainCritic<double>;

}  // namespace dfc::learner
