// FcAgent: the paper's "FC" ablation (docs/readings.md, "One DFC gradient step"): DFC with the flow
// critic alone. There is no one-step main critic, so the actor's value is read off the flow
// critic's ODE and its gradient is taken through the K Euler steps: the design the paper argues
// against (deep, K-fold recurrent gradients), kept to reproduce the ablation, not as a recommended
// agent.
//
// Networks: the distributional flow critic v(s, a, z, tau) -> 1 (critic MLP) with an EMA copy, and
// FlowActor. Adams: flow critic at flow_critic_lr, actor at actor_lr.
//
// One step:
//   1. a' = clip(mu(s', eps')), one per transition, shared by its M samples
//   2. xi~_j ~ N(0, 1), z'_j = K-step Euler ODE of the EMA flow critic at (s', a') from xi~_j
//   3. z~_j = r + gamma * mask * z'_j                                  (B x M Bellman samples)
//   4. flow matching with the same xi~_j as base (exactly DFC's step 4); Adam on the flow critic
//   5. BC flow loss and the distillation target (FlowActor)
//   6. actor: bc + alpha * distill - mean_b (1/M) sum_j z_K,j, where z_K,j is the K-step Euler ODE
//      of the *updated online* flow critic at (s, clip(mu(s, eps))) from fresh x_0 ~ N(0, 1).
//      dQ/da_pi is backpropagated through the ODE: with x_{k+1} = x_k + dt v(s, a, x_k, t_k), the
//      adjoint g_k = g_{k+1} + dt (dv/dx)^T g_{k+1} and dL/da += dt (dv/da)^T g_{k+1} per step.
//      Adam on the actor.
//   7. EMA of the flow critic (target_tau)
//   A non-finite loss or gradient at any Adam step undoes every update so far (the step
//   changes nothing, actor_critic_agent.h); the EMA moves only after all have stepped.
// Memory: step 6 keeps the caches of all K forwards (K workspaces of B * M rows, each the size of
// the flow-matching workspace), allocated once at construction.
// Not thread-safe; TrainStep allocates nothing.
#pragma once

#include <tuple>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "learner/agents/actor_critic_agent.h"
#include "learner/agents/agent.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/flow_critic.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T>
class FcAgent : public ActorCriticAgent<T, FcAgent<T>> {
 public:
  explicit FcAgent(const AgentOptions& options);

  const char* name() const { return "fc"; }
  Status TrainStep(const BatchView<T>& batch, StepMetrics& metrics);
  // The flow critic's M sorted samples; the value is their mean (FC has no main critic).
  ReturnDistribution Inspect(const T* obs, const T* action);

  // The phases of TrainStep, public for the finite-difference tests and benchmarks. Each computes
  // its loss and leaves the gradients in its networks' grad buffers without updating anything.
  // Order: BellmanSamples (fills z~ and xi~), FlowCriticGradients (uses them), ActorGradients
  // (draws its own ODE noise; reads the flow critic, never writes its gradients).
  void BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics);
  double FlowCriticGradients(const BatchView<T>& batch);
  double ActorGradients(const BatchView<T>& batch, StepMetrics& metrics);
  nn::Mlp<T>& flow_critic() { return flow_.net(); }

  // M samples of the online flow critic's K-step ODE at one (s, a), ascending.
  void ReturnSamples(const T* obs, const T* action, T* flow_sorted);

 private:
  DFC_AGENT_PARTS(FcAgent, flow_)

  // With the actor's differentiable ODE: step k's input rows [s | a_pi | x_k | t_k] and its
  // forward caches stay alive until the backward pass reaches step k.
  FlowCritic<T> flow_;
};

extern template class FcAgent<float>;
extern template class FcAgent<double>;

}  // namespace dfc::learner
