#include "learner/agents/flow_critic.h"

#include <algorithm>
#include <cstring>

#include "common/nn/polyak.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/flow_ode.h"
#include "learner/agents/losses.h"
#include "learner/agents/rows.h"
#include "learner/agents/state.h"

namespace dfc::learner {

template <typename T>
FlowCritic<T>::FlowCritic(const AgentOptions& o, bool actor_gradient)
    : o_(o),
      M_(o.num_return_samples),
      BM_(static_cast<long>(o.batch_size) * o.num_return_samples),
      actor_gradient_(actor_gradient),
      net_(CriticMlpSpec(o, 2, 1), o.seed + 21),
      target_(CriticMlpSpec(o, 2, 1), o.seed + 21),  // same seed: an exact copy
      adam_(net_.params().size(), {.learning_rate = o.flow_critic_lr}),
      ws_(net_.MakeWorkspace(static_cast<int>(BM_))),
      // The Bellman ODE produces no gradient: it runs in the run's matmul_precision.
      ode_ws_(target_.MakeInferenceWorkspace(
          static_cast<int>(BM_),
          o.return_ode_strassen ? nn::MatmulAlgorithm::kStrassen : nn::MatmulAlgorithm::kClassic,
          o.matmul_precision)) {
  const std::size_t s = o.obs_dim, a = o.action_dim, bm = BM_, w = s + a + 2;
  ode_input_ = AlignedBuffer<T>(bm * w);
  xi_tilde_ = AlignedBuffer<T>(bm);
  z_ = AlignedBuffer<T>(bm);
  velocity_ = AlignedBuffer<T>(bm);
  z_tilde_ = AlignedBuffer<T>(bm);
  fm_input_ = AlignedBuffer<T>(bm * w);
  fm_target_ = AlignedBuffer<T>(bm);
  fm_grad_ = AlignedBuffer<T>(bm);
  if (!actor_gradient) return;
  pi_inputs_.reserve(o.flow_steps);
  pi_ws_.reserve(o.flow_steps);
  for (int k = 0; k < o.flow_steps; ++k) {
    pi_inputs_.emplace_back(bm * w);
    pi_ws_.push_back(net_.MakeWorkspace(static_cast<int>(BM_)));
  }
  x_ = AlignedBuffer<T>(bm);
  adjoint_ = AlignedBuffer<T>(bm);
  dv_dinput_ = AlignedBuffer<T>(bm * w);
  dq_da_ = AlignedBuffer<T>(static_cast<std::size_t>(o.batch_size) * a);
}

template <typename T>
double FlowCritic<T>::BellmanSamples(const BatchView<T>& batch, const T* next_action, Rng& rng) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, w = s + a + 2;
  FillNormal(rng, xi_tilde_.data(), BM_);
  PutCondition(batch.next_observations, next_action, B, M_, s, a, w, ode_input_.data());
  std::memcpy(z_.data(), xi_tilde_.data(), sizeof(T) * BM_);
  EulerIntegrate(target_, static_cast<int>(BM_), s + a, 1, o_.flow_steps, ode_input_.data(),
                 z_.data(), velocity_.data(), ode_ws_);
  return BellmanTargets(batch.rewards, batch.masks, z_.data(), B, M_, o_.discount, z_tilde_.data());
}

template <typename T>
double FlowCritic<T>::Gradients(const BatchView<T>& batch, Rng& rng) {
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, w = s + a + 2;
  PutCondition(batch.observations, batch.actions, B, M_, s, a, w, fm_input_.data());
  for (int b = 0; b < B; ++b) {
    const T tau_b = static_cast<T>(rng.UniformDouble());
    for (int j = 0; j < M_; ++j) {
      const long k = static_cast<long>(b) * M_ + j;
      const T tau = o_.tau_per_sample ? static_cast<T>(rng.UniformDouble()) : tau_b;
      T* row = fm_input_.data() + k * w;
      row[s + a] = (T(1) - tau) * xi_tilde_[k] + tau * z_tilde_[k];
      row[s + a + 1] = tau;
      fm_target_[k] = z_tilde_[k] - xi_tilde_[k];
    }
  }
  const T* v = net_.Forward(fm_input_.data(), static_cast<int>(BM_), ws_);
  const double loss = MseLoss(v, fm_target_.data(), BM_, fm_grad_.data());
  net_.ZeroGrad();
  net_.Backward(fm_grad_.data(), ws_, nullptr);
  return loss;
}

template <typename T>
void FlowCritic<T>::UpdateTarget() {
  nn::PolyakUpdate<T>(net_.params(), target_.params(), static_cast<T>(o_.target_tau));
}

template <typename T>
double FlowCritic<T>::QGradient(const T* obs, const T* a_pi, Rng& rng, double* q_scale) {
  DFC_CHECK(actor_gradient_) << "FlowCritic built without its actor-gradient buffers";
  const int B = o_.batch_size, s = o_.obs_dim, a = o_.action_dim, w = s + a + 2;
  const int K = o_.flow_steps, rows = static_cast<int>(BM_);
  // Forward: the K Euler steps of the online field at (s, a_pi), each with its own input buffer
  // and caches (Backward needs both, and step k's input holds x_k, not x_K).
  FillNormal(rng, x_.data(), BM_);
  const T dt = T(1) / static_cast<T>(K);
  for (int k = 0; k < K; ++k) {
    T* input = pi_inputs_[k].data();
    PutCondition(obs, a_pi, B, M_, s, a, w, input);
    const T t = static_cast<T>(k) * dt;
    for (long r = 0; r < BM_; ++r) {
      input[r * w + s + a] = x_[r];
      input[r * w + s + a + 1] = t;
    }
    const T* v = net_.Forward(input, rows, pi_ws_[k]);
    for (long r = 0; r < BM_; ++r) x_[r] += dt * v[r];
  }
  double q_abs = 0;
  const double q = MeanOfTransitionMeans(x_.data(), B, M_, &q_abs);
  // normalize_q_loss: FQL's lam = stop_grad(1 / mean_b |Q_b|) on the flow-sample mean Q_b.
  *q_scale = o_.normalize_q_loss ? 1.0 / std::max(q_abs, 1e-6) : 1.0;
  // Backward: the loss's Q term is -lam mean_{b, j} x_K, so the adjoint starts at -lam / (B M).
  // With x_{k+1} = x_k + dt v(s, a, x_k, t_k): g_k = g_{k+1} + dt (dv/dx)^T g_{k+1}, and
  // dL/da += dt (dv/da)^T g_{k+1} per step.
  std::fill_n(adjoint_.data(), BM_, static_cast<T>(-*q_scale) / static_cast<T>(BM_));
  std::fill_n(dq_da_.data(), static_cast<long>(B) * a, T(0));
  for (int k = K - 1; k >= 0; --k) {
    net_.Backward(adjoint_.data(), pi_ws_[k], dv_dinput_.data(), nn::GradMode::kInputOnly);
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
  return q;
}

template <typename T>
void FlowCritic<T>::ReturnSamples(const T* obs, const T* action, Rng& rng, T* sorted) {
  SampleFlowReturns(net_, obs, action, o_.obs_dim, o_.action_dim, M_, o_.flow_steps, rng,
                    ode_input_.data(), velocity_.data(), sorted);
}

template <typename T>
void FlowCritic<T>::AppendState(std::vector<StateTensorT<T>>& out) {
  AppendNetworkState(out, "flow_critic", net_, adam_, &target_);
}

template <typename T>
void FlowCritic<T>::AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out) {
  out.emplace_back("flow_critic/adam_step", adam_.mutable_step());
}

template <typename T>
void FlowCritic<T>::AppendTrace(TraceParts<T>& out) {
  const int B = o_.batch_size, w = o_.obs_dim + o_.action_dim + 2;
  out.nets.push_back({"flow_critic", &net_, &adam_, &target_});
  out.draws.push_back(BufferDraw("xi_tilde", xi_tilde_.data(), {B, M_}));
  out.draws.push_back(ColumnDraw("fm_tau", fm_input_.data(), BM_, w, w - 1, {B, M_}));
  if (actor_gradient_) {
    // The actor's ODE start x_0: the z column of its first Euler step's input rows.
    out.draws.push_back(ColumnDraw("actor_x0", pi_inputs_[0].data(), BM_, w, w - 2, {B, M_}));
  }
}

template <typename T>
double FlowCritic<T>::MacsPerStep() const {
  // The target ODE, K forwards over B*M rows; flow matching forward + backward (3x) over B*M
  // rows; with the actor gradient, K forwards + K input-only backwards (2x each) over B*M rows.
  const double bm = static_cast<double>(BM_), k = o_.flow_steps, row = net_.MacsPerRow();
  return bm * row * k + 3 * bm * row + (actor_gradient_ ? 2 * k * bm * row : 0.0);
}

template class FlowCritic<float>;
template class FlowCritic<double>;

}  // namespace dfc::learner
