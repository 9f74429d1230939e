// FlowActor: FQL's actor, shared by FQL and DFC (docs/readings.md): a BC flow policy v_theta(s,
// x_t, t) trained by flow matching on the dataset actions, and a one-step policy mu_omega(s, eps)
// trained to stay close to the flow's K-step Euler samples (distillation, weight alpha, FQL's mean
// over batch and action dims) while maximising the critic's value of clip(mu(s, eps)).
//
// Call order within one agent step:
//   ComputeBcFlowGrad(s, a)          -> BC flow loss; gradients into v_theta (from current params)
//   ComputeDistillTarget(s)          -> fresh eps, a_bc = clip(ODE_theta(s, eps)), no gradient
//                                       (or DrawDistillNoise, then IntegrateDistillTarget any
//                                       time before BackwardOneStep)
//   ForwardOneStep(s)                -> mu(s, eps) with caches; a_pi = clip(mu) for the critic
//   (the agent evaluates its critic at (s, a_pi) and computes dQ/da_pi)
//   BackwardOneStep(dq_da)           -> distillation loss; gradients into mu_omega
//   AdamStep()                       -> one Adam step for each of the two networks
//   (or, in an agent's step, TryAdamStep, then CommitStep or UndoStep: the undoable update,
//   docs/architecture.md "A failed step changes nothing")
// Owns both networks, their Adams and every buffer for its batch size. Not thread-safe, except
// that Act may run beside ComputeBcFlowGrad and IntegrateDistillTarget (disjoint networks and
// buffers; FQL's step does so).
#pragma once

#include <memory>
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
void FillNormal(Rng& rng, T* out, long n);

template <typename T>
class FlowActor {
 public:
  FlowActor(const AgentOptions& options, std::uint64_t seed);

  double ComputeBcFlowGrad(const T* obs, const T* actions, Rng& rng);
  void ComputeDistillTarget(const T* obs, Rng& rng);
  // ComputeDistillTarget in two: draw eps (which ForwardOneStep needs), then integrate the ODE
  // (which only BackwardOneStep needs), so that the ODE can run beside other work.
  void DrawDistillNoise(const T* obs, Rng& rng);
  void IntegrateDistillTarget();
  // Returns a_pi = clip(mu(s, eps), -1, 1), B x A, valid until the next call.
  const T* ForwardOneStep(const T* obs);
  // dq_da: dLoss_q / d a_pi (B x A), i.e. the gradient of the Q part of the actor loss (for
  // FQL/DFC: -mean_b Q, so -1/B dQ/da). Returns the distillation loss (without alpha).
  double BackwardOneStep(const T* dq_da);
  void AdamStep();
  // The same update, undoable (nn::Adam::TryStep): nullptr, or the checkpoint name of the network
  // with a non-finite gradient. UndoStep restores both networks and Adams bitwise (those not
  // stepped stay), CommitStep keeps the update.
  const char* TryAdamStep();
  void UndoStep();
  void CommitStep();
  // Tests: sets one gradient element of the network stepped last (the one-step policy) to value.
  void PoisonGradientForTesting(T value);

  // clip(mu(s, eps)) with fresh eps for rows <= batch size.
  void Act(const T* obs, int rows, T* actions, Rng& rng);

  void AppendState(std::vector<StateTensorT<T>>& out);
  void AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out);
  // bc_flow and one_step, and the draws of the last step: next_eps (the last Act of a full
  // batch), bc_x0, bc_t, distill_eps (tests/reference/README.md).
  void AppendTrace(TraceParts<T>& out);
  double MacsPerStep() const;
  double OneStepMacsPerRow() const { return one_step_.MacsPerRow(); }
  // What the distillation target's products run in (the run's matmul_precision where honoured);
  // acting (Act) is always fp32.
  nn::MatmulPrecision distill_precision() const { return ode_ws_.precision(); }
  nn::MatmulPrecision act_precision() const { return act_ws_.precision(); }
  nn::Mlp<T>& one_step() { return one_step_; }
  nn::Mlp<T>& bc_flow() { return bc_flow_; }

 private:
  AgentOptions o_;
  int batch_;
  nn::Mlp<T> bc_flow_;   // v_theta: [s | x_t | t] -> A
  nn::Mlp<T> one_step_;  // mu_omega: [s | eps] -> A
  nn::Adam<T> bc_adam_;
  nn::Adam<T> one_step_adam_;
  nn::MlpWorkspace<T> bc_ws_;
  nn::MlpWorkspace<T> one_step_ws_;
  nn::InferenceWorkspace<T> ode_ws_;
  nn::InferenceWorkspace<T> act_ws_;
  // Buffers, batch rows each.
  AlignedBuffer<T> bc_input_, bc_target_, bc_grad_, x0_;
  AlignedBuffer<T> ode_input_, ode_velocity_, a_bc_;
  AlignedBuffer<T> pi_input_, a_pi_, mu_grad_;
  AlignedBuffer<T> act_input_;
};

extern template class FlowActor<float>;
extern template class FlowActor<double>;

}  // namespace dfc::learner
