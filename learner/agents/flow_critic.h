// FlowCritic: the distributional flow critic of DFC and FC (docs/readings.md) — a vector field
// v(s, a, z, tau) -> 1 (a critic MLP) whose K-step Euler ODE from N(0, 1) noise gives return
// samples, its EMA target, its Adam (flow_critic_lr), and the buffers of its phases:
//
//   BellmanSamples(batch, a')  steps 1-3: xi~_j ~ N(0, 1) (B x M), z'_j = the EMA target's K-step
//                              ODE at (s', a') from xi~_j, z~_j = r + gamma * mask * z'_j
//   Gradients(batch)           step 4: flow matching with the same xi~_j as base: z_tau =
//                              (1 - tau) xi~ + tau z~, target z~ - xi~, tau ~ U(0, 1) per
//                              (transition, sample) or per transition; gradients left in net()
//   TryAdamStep, UndoStep,     the update, undoable until the agent's step commits, and the EMA
//   CommitStep, UpdateTarget   (target_tau), only after the commit
//   QGradient(s, a_pi)         FC only (built with actor_gradient): the actor's value, the mean
//                              of M ODE samples of the online field at (s, a_pi), and its
//                              gradient in a_pi through the K Euler steps (adjoint method)
//
// The caller owns the random stream and passes it in, so the agent's draws keep one order.
// Owns every buffer for the batch size (QGradient's K caches only when asked for): no phase
// allocates. Thread-safety: none.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "common/rng.h"
#include "learner/agents/agent.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T>
class FlowCritic {
 public:
  // actor_gradient: allocate QGradient's K forward caches (B * M rows each).
  FlowCritic(const AgentOptions& options, bool actor_gradient);

  // Returns the mean Bellman sample. next_action: B x A.
  double BellmanSamples(const BatchView<T>& batch, const T* next_action, Rng& rng);
  // Returns the flow-matching loss (uses the last BellmanSamples).
  double Gradients(const BatchView<T>& batch, Rng& rng);
  // The undoable Adam step (nn::Adam::TryStep): nullptr, or "flow_critic" when a gradient is not
  // finite. UndoStep restores the network and its Adam bitwise (if stepped), CommitStep keeps it.
  const char* TryAdamStep() {
    return adam_.TryStep(net_.params(), net_.grads()) ? nullptr : "flow_critic";
  }
  void UndoStep() { adam_.Undo(net_.params()); }
  void CommitStep() { adam_.Commit(); }
  // Tests: sets one gradient element to value.
  void PoisonGradientForTesting(T value) { net_.grads()[net_.grads().size() / 2] = value; }
  void UpdateTarget();

  // Returns Q(s, a_pi) = mean_b (1/M) sum_j z_K,j; dq_da() then holds dLoss/da_pi of the loss
  // term -lam Q (B x A), lam in *q_scale (normalize_q_loss, else 1). The field is frozen: its
  // grads keep the flow-matching phase's.
  double QGradient(const T* obs, const T* a_pi, Rng& rng, double* q_scale);
  const T* dq_da() const { return dq_da_.data(); }

  // M samples of the online field's ODE at one (s, a), ascending.
  void ReturnSamples(const T* obs, const T* action, Rng& rng, T* sorted);

  const T* bellman_samples() const { return z_tilde_.data(); }  // B x M
  // What the Bellman ODE's products run in (the run's matmul_precision where honoured).
  nn::MatmulPrecision ode_precision() const { return ode_ws_.precision(); }
  nn::Mlp<T>& net() { return net_; }
  void AppendState(std::vector<StateTensorT<T>>& out);
  void AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out);
  // The network, xi_tilde and fm_tau (and actor_x0 after a QGradient).
  void AppendTrace(TraceParts<T>& out);
  // Target ODE + flow matching (+ QGradient's K forwards and input-only backwards).
  double MacsPerStep() const;

 private:
  AgentOptions o_;
  int M_;
  long BM_;
  bool actor_gradient_;
  nn::Mlp<T> net_;     // v(s, a, z, tau) -> 1
  nn::Mlp<T> target_;  // its EMA
  nn::Adam<T> adam_;
  nn::MlpWorkspace<T> ws_;
  nn::InferenceWorkspace<T> ode_ws_;
  AlignedBuffer<T> ode_input_, xi_tilde_, z_, velocity_, z_tilde_;
  AlignedBuffer<T> fm_input_, fm_target_, fm_grad_;
  // QGradient: the input rows and caches of each Euler step, the state and its adjoint.
  std::vector<AlignedBuffer<T>> pi_inputs_;
  std::vector<nn::MlpWorkspace<T>> pi_ws_;
  AlignedBuffer<T> x_, adjoint_, dv_dinput_, dq_da_;
};

extern template class FlowCritic<float>;
extern template class FlowCritic<double>;

}  // namespace dfc::learner
