// DfcAgent: the Distributional Flow Critic (paper Algorithm 1; the readings
// A1-A17 of docs/readings.md) on FQL's actor (FlowActor).
//
// Networks: the target distributional flow critic v(s, a, z, tau) -> 1 (critic MLP) with an EMA
// copy; the one-step main critic Z(s, a, xi) -> 1 ("noise", default) or Z(s, a) -> M quantiles
// ("quantile_head"); FlowActor. Separate Adams: flow critic 1e-4, main critic 3e-4, actor 3e-4.
//
// One step, in Algorithm 1's order:
//   1. a' = clip(mu(s', eps')), one per transition, shared by its M samples
//   2. xi~_j ~ N(0, 1), z'_j = K-step Euler ODE of the EMA flow critic at (s', a') from xi~_j
//   3. z~_j = r + gamma * mask * z'_j                                  (B x M Bellman samples)
//   4. flow matching with the same xi~_j as base: z_tau = (1 - tau) xi~ + tau z~, target z~ - xi~,
//      tau ~ U(0, 1) per (transition, sample); Adam on the flow critic
//   5. main critic: M outputs per transition (noise: Z(s, a, xi_i), sorted ascending; head: the M
//      quantiles), quantile Huber loss against z~ (kappa 1); Adam on the main critic
//   6. BC flow loss and the distillation target (FlowActor)
//   7. actor: bc + alpha * distill - mean_b (1/M) sum_i Z(s, clip(mu(s, eps)), xi_i), through the
//      updated main critic; Adam on the actor
//   8. EMA of the flow critic (tau 0.005)
//   A non-finite loss or gradient at any Adam step undoes every update so far (the step
//   changes nothing, actor_critic_agent.h); the EMA moves only after all have stepped.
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
#include "learner/agents/main_critic.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T>
class DfcAgent : public ActorCriticAgent<T, DfcAgent<T>> {
 public:
  explicit DfcAgent(const AgentOptions& options);

  const char* name() const { return "dfc"; }
  Status TrainStep(const BatchView<T>& batch, StepMetrics& metrics);
  // The main critic's M sorted samples and the flow critic's; the value is the main critic's mean.
  ReturnDistribution Inspect(const T* obs, const T* action);

  // The phases of TrainStep, public for the finite-difference tests and benchmarks. Each computes
  // its loss and leaves the gradients in its networks' grad buffers without updating anything.
  // Order: BellmanSamples (fills z~), then FlowCriticGradients / MainCriticGradients (use z~),
  // then ActorGradients (uses the main-critic phase's xi).
  void BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics);
  double FlowCriticGradients(const BatchView<T>& batch);
  double MainCriticGradients(const BatchView<T>& batch, double* main_mean);
  double ActorGradients(const BatchView<T>& batch, StepMetrics& metrics);
  nn::Mlp<T>& flow_critic() { return flow_.net(); }
  nn::Mlp<T>& main_critic() { return main_.net(); }
  // The last BellmanSamples' z~ (B x M), and the target ODE's workspace precision (tests).
  const T* bellman_samples() const { return flow_.bellman_samples(); }
  nn::MatmulPrecision ode_precision() const { return flow_.ode_precision(); }

  // The return distribution at (s, a) for one state-action pair: M sorted samples of the main
  // critic and M samples of the flow critic (its K-step ODE, online network), ascending.
  void ReturnSamples(const T* obs, const T* action, T* main_sorted, T* flow_sorted);

 private:
  DFC_AGENT_PARTS(DfcAgent, flow_, main_)

  FlowCritic<T> flow_;  // v(s, a, z, tau) -> 1 and its EMA: the Bellman samples
  MainCritic<T> main_;  // Z(s, a, xi) -> 1, or Z(s, a) -> M: the actor's value
};

extern template class DfcAgent<float>;
extern template class DfcAgent<double>;

}  // namespace dfc::learner
