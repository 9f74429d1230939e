#include "learner/agents/dc.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/nn/polyak.h"
#include "learner/agents/main_critic_q.h"
#include "learner/agents/rows.h"
#include "learner/agents/state.h"
#include "learner/agents/losses.h"

namespace dfc::learner {
namespace {

nn::MlpSpec MainCriticSpec(const AgentOptions& o) {
  const bool head = o.quantile_head;
  return {.input_dim = o.obs_dim + o.action_dim + (head ? 0 : 1),
          .hidden = o.hidden,
          .output_dim = head ? o.num_return_samples : 1,
          .layer_norm = o.critic_layer_norm};
}

Status NonFinite(const char* name) {
  return Status::Error(std::string("non-finite ") + name +
                       "; the step was abandoned before that network's update");
}

}  // namespace

template <typename T>
DcAgent<T>::DcAgent(const AgentOptions& o)
    : o_(o),
      M_(o.num_return_samples),
      BM_(static_cast<long>(o.batch_size) * o.num_return_samples),
      main_rows_(o.quantile_head ? o.batch_size : static_cast<int>(BM_)),
      rng_(o.seed),
      main_(MainCriticSpec(o), o.seed + 22),
      main_target_(MainCriticSpec(o), o.seed + 22),
      main_adam_(main_.params().size(), {.learning_rate = o.critic_lr}),
      main_ws_(main_.MakeWorkspace(main_rows_)),
      target_ws_(main_target_.MakeInferenceWorkspace(main_rows_)),
      actor_(o, o.seed) {
  const std::size_t s = o.obs_dim, a = o.action_dim, bm = BM_, b = o.batch_size;
  const std::size_t width = o.quantile_head ? s + a : s + a + 1;
  const std::size_t rows = main_rows_;
  next_action_ = AlignedBuffer<T>(b * a);
  xi_tilde_ = AlignedBuffer<T>(bm);
  target_input_ = AlignedBuffer<T>(rows * width);
  z_next_ = AlignedBuffer<T>(bm);
  z_tilde_ = AlignedBuffer<T>(bm);
  xi_ = AlignedBuffer<T>(bm);
  main_input_ = AlignedBuffer<T>(rows * width);
  main_grad_ = AlignedBuffer<T>(bm);
  pi_input_ = AlignedBuffer<T>(rows * width);
  dq_dinput_ = AlignedBuffer<T>(rows * width);
  dq_da_ = AlignedBuffer<T>(b * a);
  q_grad_ = AlignedBuffer<T>(bm);
  order_ = AlignedBuffer<int>(bm);
}

// Noise critic: row (b, i) = [s_b | a_b | xi_bi]; quantile head: row b = [s_b | a_b].
template <typename T>
void DcAgent<T>::MainCriticInput(const T* obs, const T* actions, const T* xi, int batch,
                                 T* input) const {
  const int s = o_.obs_dim, a = o_.action_dim;
  const int reps = o_.quantile_head ? 1 : M_, w = o_.quantile_head ? s + a : s + a + 1;
  PutCondition(obs, actions, batch, reps, s, a, w, input);
  if (o_.quantile_head) return;
  for (long k = 0; k < static_cast<long>(batch) * M_; ++k) input[k * w + s + a] = xi[k];
}

template <typename T>
void DcAgent<T>::BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics) {
  const int B = o_.batch_size;
  actor_.Act(batch.next_observations, B, next_action_.data(), rng_);
  // The head ignores noise; drawing it anyway keeps the RNG stream the same for both variants.
  FillNormal(rng_, xi_tilde_.data(), BM_);
  MainCriticInput(batch.next_observations, next_action_.data(), xi_tilde_.data(), B,
                  target_input_.data());
  // Noise: B*M rows of one output; head: B rows of M outputs. Both give B x M row-major samples.
  main_target_.Infer(target_input_.data(), main_rows_, z_next_.data(), target_ws_);
  metrics.emplace_back("bellman_mean", BellmanTargets(batch.rewards, batch.masks, z_next_.data(), B,
                                                      M_, o_.discount, z_tilde_.data()));
}

template <typename T>
double DcAgent<T>::MainCriticGradients(const BatchView<T>& batch, double* main_mean) {
  const int B = o_.batch_size;
  FillNormal(rng_, xi_.data(), BM_);
  MainCriticInput(batch.observations, batch.actions, xi_.data(), B, main_input_.data());
  const T* zq = main_.Forward(main_input_.data(), main_rows_, main_ws_);
  const double loss =
      QuantileHuberLoss(zq, z_tilde_.data(), B, M_, o_.huber_kappa,
                        /*sort=*/!o_.quantile_head, order_.data(), main_grad_.data());
  *main_mean = 0;
  for (long k = 0; k < BM_; ++k) *main_mean += zq[k] / BM_;
  main_.ZeroGrad();
  main_.Backward(main_grad_.data(), main_ws_, nullptr);
  return loss;
}

template <typename T>
double DcAgent<T>::ActorGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim;
  const double bc_loss = actor_.ComputeBcFlowGrad(batch.observations, batch.actions, rng_);
  actor_.ComputeDistillTarget(batch.observations, rng_);
  const T* a_pi = actor_.ForwardOneStep(batch.observations);
  // Q(s, a_pi) = (1/M) sum_i Z(s, a_pi, xi_i), with the xi_i of the main-critic phase.
  MainCriticInput(batch.observations, a_pi, xi_.data(), B, pi_input_.data());
  double q_scale = 1;
  const double q_pi = MainCriticQGradient(
      main_, main_ws_, pi_input_.data(), B, M_, o_.quantile_head, s, a, o_.normalize_q_loss,
      q_grad_.data(), dq_dinput_.data(), dq_da_.data(), &q_scale);
  const double distill = actor_.BackwardOneStep(dq_da_.data());
  metrics.emplace_back("bc_flow_loss", bc_loss);
  metrics.emplace_back("distill_loss", distill);
  metrics.emplace_back("q_pi_mean", q_pi);
  return bc_loss + o_.alpha * distill - q_scale * q_pi;
}

template <typename T>
Status DcAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  DFC_CHECK(batch.rows == o_.batch_size)
      << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
  metrics.clear();
  BellmanSamples(batch, metrics);  // 1-3
  double main_mean = 0;
  const double main_loss = MainCriticGradients(batch, &main_mean);  // 4
  metrics.emplace_back("main_critic_loss", main_loss);
  metrics.emplace_back("main_critic_mean", main_mean);
  if (!std::isfinite(main_loss)) return NonFinite("main_critic_loss");
  main_adam_.Step(main_.params(), main_.grads());
  const double actor_loss = ActorGradients(batch, metrics);  // 5-6
  metrics.emplace_back("actor_loss", actor_loss);
  if (!std::isfinite(actor_loss)) return NonFinite("actor_loss");
  actor_.AdamStep();
  nn::PolyakUpdate<T>(main_.params(), main_target_.params(), static_cast<T>(o_.target_tau));  // 7
  return Status::Ok();
}

template <typename T>
void DcAgent<T>::Act(const T* obs, int rows, T* actions) {
  actor_.Act(obs, rows, actions, rng_);
}

template <typename T>
void DcAgent<T>::ReturnSamples(const T* obs, const T* action, T* main_sorted) {
  const int rows = o_.quantile_head ? 1 : M_;
  FillNormal(rng_, xi_.data(), M_);
  MainCriticInput(obs, action, xi_.data(), 1, main_input_.data());
  nn::InferenceWorkspace<T> ws = main_.MakeInferenceWorkspace(rows);
  main_.Infer(main_input_.data(), rows, main_sorted, ws);
  std::sort(main_sorted, main_sorted + M_);
}

template <typename T>
std::vector<StateTensorT<T>> DcAgent<T>::State() {
  std::vector<StateTensorT<T>> out;
  AppendNetworkState(out, "main_critic", main_, main_adam_, &main_target_);
  actor_.AppendState(out);
  return out;
}

template <typename T>
std::vector<std::pair<std::string, std::int64_t*>> DcAgent<T>::Counters() {
  std::vector<std::pair<std::string, std::int64_t*>> out;
  out.emplace_back("main_critic/adam_step", main_adam_.mutable_step());
  actor_.AppendCounters(out);
  return out;
}

template <typename T>
void DcAgent<T>::AppendTrace(TraceParts<T>& out) {
  const int B = o_.batch_size;
  out.nets.push_back({"main_critic", &main_, &main_adam_, &main_target_});
  actor_.AppendTrace(out);
  out.draws.push_back(BufferDraw("xi_tilde", xi_tilde_.data(), {B, M_}));
  out.draws.push_back(BufferDraw("xi", xi_.data(), {B, M_}));
}

template <typename T>
double DcAgent<T>::MacsPerStep() const {
  // Per step: next action (B one-step rows); the target's forward over its rows; the main critic
  // forward + backward (3x) and the actor's Q term (forward + input-only backward, 2x) over its
  // rows; the actor's own networks.
  const double rows = main_rows_;
  return o_.batch_size * actor_.OneStepMacsPerRow() + 6 * rows * main_.MacsPerRow() +
         actor_.MacsPerStep();
}

template class DcAgent<float>;
template class DcAgent<double>;

}  // namespace dfc::learner
