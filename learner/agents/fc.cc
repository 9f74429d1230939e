#include "learner/agents/fc.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/nn/polyak.h"
#include "learner/agents/flow_ode.h"
#include "learner/agents/rows.h"
#include "learner/agents/state.h"
#include "learner/agents/losses.h"

namespace dfc::learner {
namespace {

nn::MlpSpec FlowCriticSpec(const AgentOptions& o) {
  return {.input_dim = o.obs_dim + o.action_dim + 2,
          .hidden = o.hidden,
          .output_dim = 1,
          .layer_norm = o.critic_layer_norm};
}

Status NonFinite(const char* name) {
  return Status::Error(std::string("non-finite ") + name +
                       "; the step was abandoned before that network's update");
}

}  // namespace

template <typename T>
FcAgent<T>::FcAgent(const AgentOptions& o)
    : o_(o),
      M_(o.num_return_samples),
      BM_(static_cast<long>(o.batch_size) * o.num_return_samples),
      rng_(o.seed),
      flow_(FlowCriticSpec(o), o.seed + 21),
      flow_target_(FlowCriticSpec(o), o.seed + 21),
      flow_adam_(flow_.params().size(), {.learning_rate = o.flow_critic_lr}),
      flow_ws_(flow_.MakeWorkspace(static_cast<int>(BM_))),
      ode_ws_(flow_target_.MakeInferenceWorkspace(
          static_cast<int>(BM_),
          o.return_ode_strassen ? nn::MatmulAlgorithm::kStrassen : nn::MatmulAlgorithm::kClassic)),
      actor_(o, o.seed) {
  const std::size_t s = o.obs_dim, a = o.action_dim, bm = BM_, b = o.batch_size, w = s + a + 2;
  pi_inputs_.reserve(o.flow_steps);
  pi_ws_.reserve(o.flow_steps);
  for (int k = 0; k < o.flow_steps; ++k) {
    pi_inputs_.emplace_back(bm * w);
    pi_ws_.push_back(flow_.MakeWorkspace(static_cast<int>(BM_)));
  }
  next_action_ = AlignedBuffer<T>(b * a);
  ode_input_ = AlignedBuffer<T>(bm * w);
  xi_tilde_ = AlignedBuffer<T>(bm);
  z_ = AlignedBuffer<T>(bm);
  velocity_ = AlignedBuffer<T>(bm);
  z_tilde_ = AlignedBuffer<T>(bm);
  fm_input_ = AlignedBuffer<T>(bm * w);
  fm_target_ = AlignedBuffer<T>(bm);
  fm_grad_ = AlignedBuffer<T>(bm);
  x_ = AlignedBuffer<T>(bm);
  adjoint_ = AlignedBuffer<T>(bm);
  dv_dinput_ = AlignedBuffer<T>(bm * w);
  dq_da_ = AlignedBuffer<T>(b * a);
}

template <typename T>
void FcAgent<T>::BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics) {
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
double FcAgent<T>::FlowCriticGradients(const BatchView<T>& batch) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, w = s + a + 2;
  PutCondition(batch.observations, batch.actions, B, M_, s, a, w, fm_input_.data());
  for (int b = 0; b < B; ++b) {
    const T tau_b = static_cast<T>(rng_.UniformDouble());
    for (int j = 0; j < M_; ++j) {
      const long k = static_cast<long>(b) * M_ + j;
      const T tau = o_.tau_per_sample ? static_cast<T>(rng_.UniformDouble()) : tau_b;
      T* row = fm_input_.data() + k * w;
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
double FcAgent<T>::ActorGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, w = s + a + 2;
  const int K = o_.flow_steps, rows = static_cast<int>(BM_);
  const double bc_loss = actor_.ComputeBcFlowGrad(batch.observations, batch.actions, rng_);
  actor_.ComputeDistillTarget(batch.observations, rng_);
  const T* a_pi = actor_.ForwardOneStep(batch.observations);
  // Forward: the K Euler steps of the online flow critic at (s, a_pi), each with its own input
  // buffer and caches (Backward needs both, and step k's input holds x_k, not x_K).
  FillNormal(rng_, x_.data(), BM_);
  const T dt = T(1) / static_cast<T>(K);
  for (int k = 0; k < K; ++k) {
    T* input = pi_inputs_[k].data();
    PutCondition(batch.observations, a_pi, B, M_, s, a, w, input);
    const T t = static_cast<T>(k) * dt;
    for (long r = 0; r < BM_; ++r) {
      input[r * w + s + a] = x_[r];
      input[r * w + s + a + 1] = t;
    }
    const T* v = flow_.Forward(input, rows, pi_ws_[k]);
    for (long r = 0; r < BM_; ++r) x_[r] += dt * v[r];
  }
  double q_abs = 0;
  const double q_pi = MeanOfTransitionMeans(x_.data(), B, M_, &q_abs);
  // normalize_q_loss: FQL's lam = stop_grad(1 / mean_b |Q_b|) on the flow-sample mean Q_b.
  const double q_scale = o_.normalize_q_loss ? 1.0 / std::max(q_abs, 1e-6) : 1.0;
  // Backward: the loss's Q term is -lam mean_{b, j} x_K, so the adjoint starts at -lam / (B M).
  // The flow critic is frozen here (input gradients only); its grads keep the flow-matching
  // phase's.
  std::fill_n(adjoint_.data(), BM_, static_cast<T>(-q_scale) / static_cast<T>(BM_));
  std::fill_n(dq_da_.data(), static_cast<long>(B) * a, T(0));
  for (int k = K - 1; k >= 0; --k) {
    flow_.Backward(adjoint_.data(), pi_ws_[k], dv_dinput_.data(), nn::GradMode::kInputOnly);
    for (int b = 0; b < B; ++b) {
      T* dq = dq_da_.data() + static_cast<long>(b) * a;
      for (int j = 0; j < M_; ++j) {
        const long r = static_cast<long>(b) * M_ + j;
        const T* dv = dv_dinput_.data() + r * w;
        for (int d = 0; d < a; ++d) dq[d] += dt * dv[s + d];  // the M replicas share a_pi
        adjoint_[r] += dt * dv[s + a];                        // d x_{k+1} / d x_k = 1 + dt dv/dx
      }
    }
  }
  const double distill = actor_.BackwardOneStep(dq_da_.data());
  metrics.emplace_back("bc_flow_loss", bc_loss);
  metrics.emplace_back("distill_loss", distill);
  metrics.emplace_back("q_pi_mean", q_pi);
  return bc_loss + o_.alpha * distill - q_scale * q_pi;
}

template <typename T>
Status FcAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  DFC_CHECK(batch.rows == o_.batch_size)
      << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
  metrics.clear();
  BellmanSamples(batch, metrics);                       // 1-3
  const double flow_loss = FlowCriticGradients(batch);  // 4
  metrics.emplace_back("flow_critic_loss", flow_loss);
  if (!std::isfinite(flow_loss)) return NonFinite("flow_critic_loss");
  flow_adam_.Step(flow_.params(), flow_.grads());
  const double actor_loss = ActorGradients(batch, metrics);  // 5-6, through the updated critic
  metrics.emplace_back("actor_loss", actor_loss);
  if (!std::isfinite(actor_loss)) return NonFinite("actor_loss");
  actor_.AdamStep();
  nn::PolyakUpdate<T>(flow_.params(), flow_target_.params(), static_cast<T>(o_.target_tau));  // 7
  return Status::Ok();
}

template <typename T>
void FcAgent<T>::Act(const T* obs, int rows, T* actions) {
  actor_.Act(obs, rows, actions, rng_);
}

template <typename T>
void FcAgent<T>::ReturnSamples(const T* obs, const T* action, T* flow_sorted) {
  SampleFlowReturns(flow_, obs, action, o_.obs_dim, o_.action_dim, M_, o_.flow_steps, rng_,
                    ode_input_.data(), velocity_.data(), flow_sorted);
}

template <typename T>
std::vector<StateTensorT<T>> FcAgent<T>::State() {
  std::vector<StateTensorT<T>> out;
  AppendNetworkState(out, "flow_critic", flow_, flow_adam_, &flow_target_);
  actor_.AppendState(out);
  return out;
}

template <typename T>
std::vector<std::pair<std::string, std::int64_t*>> FcAgent<T>::Counters() {
  std::vector<std::pair<std::string, std::int64_t*>> out;
  out.emplace_back("flow_critic/adam_step", flow_adam_.mutable_step());
  actor_.AppendCounters(out);
  return out;
}

template <typename T>
void FcAgent<T>::AppendTrace(TraceParts<T>& out) {
  const int B = o_.batch_size, w = o_.obs_dim + o_.action_dim + 2;
  out.nets.push_back({"flow_critic", &flow_, &flow_adam_, &flow_target_});
  actor_.AppendTrace(out);
  out.draws.push_back(BufferDraw("xi_tilde", xi_tilde_.data(), {B, M_}));
  out.draws.push_back(ColumnDraw("fm_tau", fm_input_.data(), BM_, w, w - 1, {B, M_}));
  // The actor's ODE start x_0: the z column of its first Euler step's input rows.
  out.draws.push_back(ColumnDraw("actor_x0", pi_inputs_[0].data(), BM_, w, w - 2, {B, M_}));
}

template <typename T>
double FcAgent<T>::MacsPerStep() const {
  // Per step: next action (B one-step rows); the target ODE, K forwards over B*M rows; flow
  // matching forward + backward (3x) over B*M rows; the actor's ODE, K forwards + K input-only
  // backwards (2x each) over B*M rows; the actor's own networks.
  const double bm = static_cast<double>(BM_);
  const double k = o_.flow_steps;
  return o_.batch_size * actor_.OneStepMacsPerRow() + bm * flow_.MacsPerRow() * k +
         3 * bm * flow_.MacsPerRow() + 2 * k * bm * flow_.MacsPerRow() + actor_.MacsPerStep();
}

template class FcAgent<float>;
template class FcAgent<double>;

}  // namespace dfc::learner
