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
// Not thread-safe; TrainStep allocates nothing.
#pragma once

#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "learner/agents/agent.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T>
class DcAgent {
 public:
  explicit DcAgent(const AgentOptions& options);

  const AgentOptions& options() const { return o_; }
  const char* name() const { return "dc"; }
  Status TrainStep(const BatchView<T>& batch, StepMetrics& metrics);
  void Act(const T* obs, int rows, T* actions);
  std::vector<StateTensorT<T>> State();
  std::vector<std::pair<std::string, std::int64_t*>> Counters();
  Rng& rng() { return rng_; }
  double MacsPerStep() const;
  // Its networks and the last TrainStep's draws, for a step trace (learner/step_trace.h).
  void AppendTrace(TraceParts<T>& out);

  // The phases of TrainStep, public for the finite-difference tests and benchmarks. Each computes
  // its loss and leaves the gradients in its networks' grad buffers without updating anything.
  // Order: BellmanSamples (fills z~), MainCriticGradients (uses z~, draws xi), ActorGradients
  // (uses the main-critic phase's xi).
  void BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics);
  double MainCriticGradients(const BatchView<T>& batch, double* main_mean);
  double ActorGradients(const BatchView<T>& batch, StepMetrics& metrics);
  nn::Mlp<T>& main_critic() { return main_; }
  nn::Mlp<T>& main_target() { return main_target_; }
  FlowActor<T>& actor() { return actor_; }
  // The Bellman samples of the last BellmanSamples, B x M.
  const T* bellman_samples() const { return z_tilde_.data(); }

  // M samples (noise: fresh xi) or the M quantiles of the online main critic at one (s, a),
  // ascending.
  void ReturnSamples(const T* obs, const T* action, T* main_sorted);

 private:
  void MainCriticInput(const T* obs, const T* actions, const T* xi, int batch, T* input) const;

  AgentOptions o_;
  int M_;
  long BM_;
  int main_rows_;  // rows of one batch's critic forward: B (head) or B * M (noise)
  Rng rng_;
  nn::Mlp<T> main_;         // Z(s, a, xi) -> 1, or Z(s, a) -> M
  nn::Mlp<T> main_target_;  // its EMA
  nn::Adam<T> main_adam_;
  nn::MlpWorkspace<T> main_ws_;
  nn::InferenceWorkspace<T> target_ws_;
  FlowActor<T> actor_;
  AlignedBuffer<T> next_action_, xi_tilde_, target_input_, z_next_, z_tilde_;
  AlignedBuffer<T> xi_, main_input_, main_grad_, pi_input_, dq_dinput_, dq_da_, q_grad_;
  AlignedBuffer<int> order_;
};

extern template class DcAgent<float>;
extern template class DcAgent<double>;

}  // namespace dfc::learner
