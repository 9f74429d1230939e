#include "learner/agents/dfc.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/nn/polyak.h"
#include "learner/agents/flow_ode.h"
#include "learner/agents/main_critic_q.h"
#include "learner/agents/rows.h"
#include "learner/agents/state.h"
#include "learner/agents/losses.h"

namespace dfc::learner {
namespace {

nn::MlpSpec CriticSpec(const AgentOptions& o, int input_dim, int output_dim) {
  return {.input_dim = input_dim,
          .hidden = o.hidden,
          .output_dim = output_dim,
          .layer_norm = o.critic_layer_norm};
}

}  // namespace

template <typename T>
DfcAgent<T>::DfcAgent(const AgentOptions& o)
    : o_(o),
      M_(o.num_return_samples),
      BM_(static_cast<long>(o.batch_size) * o.num_return_samples),
      rng_(o.seed),
      flow_(CriticSpec(o, o.obs_dim + o.action_dim + 2, 1), o.seed + 21),
      flow_target_(CriticSpec(o, o.obs_dim + o.action_dim + 2, 1), o.seed + 21),
      main_(o.quantile_head ? CriticSpec(o, o.obs_dim + o.action_dim, o.num_return_samples)
                            : CriticSpec(o, o.obs_dim + o.action_dim + 1, 1),
            o.seed + 22),
      flow_adam_(flow_.params().size(), {.learning_rate = o.flow_critic_lr}),
      main_adam_(main_.params().size(), {.learning_rate = o.critic_lr}),
      flow_ws_(flow_.MakeWorkspace(static_cast<int>(BM_))),
      main_ws_(main_.MakeWorkspace(o.quantile_head ? o.batch_size : static_cast<int>(BM_))),
      ode_ws_(flow_target_.MakeInferenceWorkspace(
          static_cast<int>(BM_),
          o.return_ode_strassen ? nn::MatmulAlgorithm::kStrassen : nn::MatmulAlgorithm::kClassic)),
      actor_(o, o.seed) {
  const std::size_t s = o.obs_dim, a = o.action_dim, bm = BM_, b = o.batch_size;
  next_action_ = AlignedBuffer<T>(b * a);
  ode_input_ = AlignedBuffer<T>(bm * (s + a + 2));
  xi_tilde_ = AlignedBuffer<T>(bm);
  z_ = AlignedBuffer<T>(bm);
  velocity_ = AlignedBuffer<T>(bm);
  z_tilde_ = AlignedBuffer<T>(bm);
  fm_input_ = AlignedBuffer<T>(bm * (s + a + 2));
  fm_target_ = AlignedBuffer<T>(bm);
  fm_grad_ = AlignedBuffer<T>(bm);
  xi_ = AlignedBuffer<T>(bm);
  const std::size_t main_rows = o.quantile_head ? b : bm;
  const std::size_t main_width = o.quantile_head ? s + a : s + a + 1;
  main_input_ = AlignedBuffer<T>(main_rows * main_width);
  main_grad_ = AlignedBuffer<T>(bm);
  pi_input_ = AlignedBuffer<T>(main_rows * main_width);
  dq_dinput_ = AlignedBuffer<T>(main_rows * main_width);
  dq_da_ = AlignedBuffer<T>(b * a);
  q_grad_ = AlignedBuffer<T>(bm);
  order_ = AlignedBuffer<int>(bm);
}

// Noise critic: row (b, i) = [s_b | a_b | xi_bi]; quantile head: row b = [s_b | a_b].
template <typename T>
void DfcAgent<T>::MainCriticInput(const T* obs, const T* actions, const T* xi, T* input) const {
  const int s = o_.obs_dim, a = o_.action_dim, B = o_.batch_size;
  if (o_.quantile_head) {
    PutCondition(obs, actions, B, 1, s, a, s + a, input);
    return;
  }
  PutCondition(obs, actions, B, M_, s, a, s + a + 1, input);
  for (long k = 0; k < BM_; ++k) input[k * (s + a + 1) + s + a] = xi[k];
}

namespace {

Status NonFinite(const char* name) {
  return Status::Error(std::string("non-finite ") + name +
                       "; the step was abandoned before that network's update");
}

}  // namespace

template <typename T>
void DfcAgent<T>::BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, w = s + a + 2;
  actor_.Act(batch.next_observations, B, next_action_.data(), rng_);
  FillNormal(rng_, xi_tilde_.data(), BM_);
  PutCondition(batch.next_observations, next_action_.data(), B, M_, s, a, w, ode_input_.data());
  std::memcpy(z_.data(), xi_tilde_.data(), sizeof(T) * BM_);
  EulerIntegrate(flow_target_, static_cast<int>(BM_), s + a, 1, o_.flow_steps, ode_input_.data(),
                 z_.data(), velocity_.data(), ode_ws_);
  metrics.emplace_back("bellman_mean", BellmanTargets(batch.rewards, batch.masks, z_.data(), B, M_,
                                                      o_.discount, z_tilde_.data()));
}

template <typename T>
double DfcAgent<T>::FlowCriticGradients(const BatchView<T>& batch) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, w = s + a + 2;
  for (int b = 0; b < B; ++b) {
    const T tau_b = static_cast<T>(rng_.UniformDouble());
    for (int j = 0; j < M_; ++j) {
      const long k = static_cast<long>(b) * M_ + j;
      const T tau = o_.tau_per_sample ? static_cast<T>(rng_.UniformDouble()) : tau_b;
      T* row = fm_input_.data() + k * w;
      std::memcpy(row, batch.observations + static_cast<long>(b) * s, sizeof(T) * s);
      std::memcpy(row + s, batch.actions + static_cast<long>(b) * a, sizeof(T) * a);
      row[s + a] = (T(1) - tau) * xi_tilde_[k] + tau * z_tilde_[k];
      row[s + a + 1] = tau;
      fm_target_[k] = z_tilde_[k] - xi_tilde_[k];
    }
  }
  const T* v = flow_.Forward(fm_input_.data(), static_cast<int>(BM_), flow_ws_);
  const double loss = MseLoss(v, fm_target_.data(), BM_, fm_grad_.data());
  flow_.ZeroGrad();
  flow_.Backward(fm_grad_.data(), flow_ws_, nullptr);
  return loss;
}

template <typename T>
double DfcAgent<T>::MainCriticGradients(const BatchView<T>& batch, double* main_mean) {
  const int B = o_.batch_size;
  const int main_rows = o_.quantile_head ? B : static_cast<int>(BM_);
  FillNormal(rng_, xi_.data(), BM_);
  MainCriticInput(batch.observations, batch.actions, xi_.data(), main_input_.data());
  const T* zq = main_.Forward(main_input_.data(), main_rows, main_ws_);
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
double DfcAgent<T>::ActorGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim;
  const double bc_loss = actor_.ComputeBcFlowGrad(batch.observations, batch.actions, rng_);
  actor_.ComputeDistillTarget(batch.observations, rng_);
  const T* a_pi = actor_.ForwardOneStep(batch.observations);
  // Q(s, a_pi) = (1/M) sum_i Z(s, a_pi, xi_i), with the xi_i of the main-critic phase.
  MainCriticInput(batch.observations, a_pi, xi_.data(), pi_input_.data());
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
Status DfcAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  DFC_CHECK(batch.rows == o_.batch_size)
      << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
  metrics.clear();
  BellmanSamples(batch, metrics);                       // 1-3
  const double flow_loss = FlowCriticGradients(batch);  // 4
  metrics.emplace_back("flow_critic_loss", flow_loss);
  if (!std::isfinite(flow_loss)) return NonFinite("flow_critic_loss");
  flow_adam_.Step(flow_.params(), flow_.grads());
  double main_mean = 0;
  const double main_loss = MainCriticGradients(batch, &main_mean);  // 5
  metrics.emplace_back("main_critic_loss", main_loss);
  metrics.emplace_back("main_critic_mean", main_mean);
  if (!std::isfinite(main_loss)) return NonFinite("main_critic_loss");
  main_adam_.Step(main_.params(), main_.grads());
  const double actor_loss = ActorGradients(batch, metrics);  // 6-7
  metrics.emplace_back("actor_loss", actor_loss);
  if (!std::isfinite(actor_loss)) return NonFinite("actor_loss");
  actor_.AdamStep();
  nn::PolyakUpdate<T>(flow_.params(), flow_target_.params(), static_cast<T>(o_.target_tau));  // 8
  return Status::Ok();
}

template <typename T>
void DfcAgent<T>::Act(const T* obs, int rows, T* actions) {
  actor_.Act(obs, rows, actions, rng_);
}

template <typename T>
void DfcAgent<T>::ReturnSamples(const T* obs, const T* action, T* main_sorted, T* flow_sorted) {
  const int s = o_.obs_dim, a = o_.action_dim;
  // Main critic: one transition's M outputs (row 0 of the batch-shaped buffers).
  FillNormal(rng_, xi_.data(), M_);
  if (o_.quantile_head) {
    std::memcpy(main_input_.data(), obs, sizeof(T) * s);
    std::memcpy(main_input_.data() + s, action, sizeof(T) * a);
    nn::InferenceWorkspace<T> ws = main_.MakeInferenceWorkspace(1);
    main_.Infer(main_input_.data(), 1, main_sorted, ws);
  } else {
    for (int i = 0; i < M_; ++i) {
      T* row = main_input_.data() + static_cast<long>(i) * (s + a + 1);
      std::memcpy(row, obs, sizeof(T) * s);
      std::memcpy(row + s, action, sizeof(T) * a);
      row[s + a] = xi_[i];
    }
    nn::InferenceWorkspace<T> ws = main_.MakeInferenceWorkspace(M_);
    main_.Infer(main_input_.data(), M_, main_sorted, ws);
  }
  std::sort(main_sorted, main_sorted + M_);
  // Flow critic: M ODE samples of the online network at (s, a).
  SampleFlowReturns(flow_, obs, action, s, a, M_, o_.flow_steps, rng_, ode_input_.data(),
                    velocity_.data(), flow_sorted);
}

template <typename T>
std::vector<StateTensorT<T>> DfcAgent<T>::State() {
  std::vector<StateTensorT<T>> out;
  AppendNetworkState(out, "flow_critic", flow_, flow_adam_, &flow_target_);
  AppendNetworkState(out, "main_critic", main_, main_adam_);
  actor_.AppendState(out);
  return out;
}

template <typename T>
std::vector<std::pair<std::string, std::int64_t*>> DfcAgent<T>::Counters() {
  std::vector<std::pair<std::string, std::int64_t*>> out;
  out.emplace_back("flow_critic/adam_step", flow_adam_.mutable_step());
  out.emplace_back("main_critic/adam_step", main_adam_.mutable_step());
  actor_.AppendCounters(out);
  return out;
}

template <typename T>
void DfcAgent<T>::AppendTrace(TraceParts<T>& out) {
  const int B = o_.batch_size, w = o_.obs_dim + o_.action_dim + 2;
  out.nets.push_back({"flow_critic", &flow_, &flow_adam_, &flow_target_});
  out.nets.push_back({"main_critic", &main_, &main_adam_, nullptr});
  actor_.AppendTrace(out);
  out.draws.push_back(BufferDraw("xi_tilde", xi_tilde_.data(), {B, M_}));
  out.draws.push_back(ColumnDraw("fm_tau", fm_input_.data(), BM_, w, w - 1, {B, M_}));
  out.draws.push_back(BufferDraw("xi", xi_.data(), {B, M_}));
}

template <typename T>
double DfcAgent<T>::MacsPerStep() const {
  // Per step: next action (B one-step rows); the target ODE, K forwards over B*M rows; flow
  // matching forward + backward over B*M rows (3x); the main critic forward + backward (3x) and the
  // actor's Q term (forward + input-only backward, 2x) over its rows; the actor's own networks.
  const double bm = static_cast<double>(BM_);
  const double main_rows = o_.quantile_head ? o_.batch_size : bm;
  return o_.batch_size * actor_.OneStepMacsPerRow() + bm * flow_.MacsPerRow() * o_.flow_steps +
         3 * bm * flow_.MacsPerRow() + 5 * main_rows * main_.MacsPerRow() + actor_.MacsPerStep();
}

template class DfcAgent<float>;
template class DfcAgent<double>;

}  // namespace dfc::learner
