// DcAgent: the paper's "DC" ablation (docs/readings.md, "One DFC gradient step"): DFC without the
// flow critic. The distributional one-step critic bootstraps from its own EMA target instead of
// from the flow critic's ODE samples, i.e. a quantile-regression critic (noise-to-return generator
// by default) under FQL's actor.
//
// Networks: the main critic Z(s, a, xi) -> 1 ("noise", default) or Z(s, a) -> M quantiles
// ("quantile_head"), with an EMA copy; FlowActor. Adams: main critic at critic_lr, actor at
// actor_lr.
//
// One step:
//   1. a' = clip(mu(s', eps')), one per transition, shared by its M samples
//   2. noise: xi~_j ~ N(0, 1), z'_j = Ztarget(s', a', xi~_j) (M fresh xi~ per transition);
//      head: z'_j = the target's j-th output at (s', a')
//   3. z~_j = r + gamma * mask * z'_j                                  (B x M Bellman samples)
//   4. main critic: M outputs per transition (noise: Z(s, a, xi_i), sorted ascending; head: the M
//      quantiles), quantile Huber loss against z~ (huber_kappa); Adam on the main critic
//   5. BC flow loss and the distillation target (FlowActor)
//   6. actor: bc + alpha * distill - mean_b (1/M) sum_i Z(s, clip(mu(s, eps)), xi_i), through the
//      updated main critic (the xi_i of step 4); Adam on the actor
//   7. EMA of the main critic (target_tau)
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
#include "learner/agents/main_critic.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T>
class DcAgent : public ActorCriticAgent<T, DcAgent<T>> {
 public:
  explicit DcAgent(const AgentOptions& options);

  const char* name() const { return "dc"; }
  Status TrainStep(const BatchView<T>& batch, StepMetrics& metrics);
  // The main critic's M sorted samples; the value is their mean.
  ReturnDistribution Inspect(const T* obs, const T* action);

  // The phases of TrainStep, public for the finite-difference tests and benchmarks. Each computes
  // its loss and leaves the gradients in its networks' grad buffers without updating anything.
  // Order: BellmanSamples (fills z~), MainCriticGradients (uses z~, draws xi), ActorGradients
  // (uses the main-critic phase's xi).
  void BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics);
  double MainCriticGradients(const BatchView<T>& batch, double* main_mean);
  double ActorGradients(const BatchView<T>& batch, StepMetrics& metrics);
  nn::Mlp<T>& main_critic() { return main_.net(); }
  nn::Mlp<T>& main_target() { return main_.target(); }
  // The Bellman samples of the last BellmanSamples, B x M.
  const T* bellman_samples() const { return main_.bellman_samples(); }

  // M samples (noise: fresh xi) or the M quantiles of the online main critic at one (s, a),
  // ascending.
  void ReturnSamples(const T* obs, const T* action, T* main_sorted);

 private:
  DFC_AGENT_PARTS(DcAgent, main_)

  MainCritic<T> main_;  // with its EMA target, which its Bellman samples come from
};

extern template class DcAgent<float>;
extern template class DcAgent<double>;

}  // namespace dfc::learner
