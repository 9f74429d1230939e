// FqlAgent: Flow Q-Learning as published (seohongpark/fql agents/fql.py; docs/readings.md F2-F4):
// a critic ensemble Q_k(s, a) (num_critics members, LayerNorm) with an EMA target, and FlowActor.
// One step computes every loss and gradient from the same pre-update parameters, then takes the
// Adam steps and the Polyak update:
//   a' = clip(mu(s', eps')), y = r + gamma * mask * agg_k Qtarget_k(s', a')  (agg: mean or min)
//   critic loss = mean_{k, b} (Q_k(s, a) - y)^2
//   actor loss  = bc_flow + alpha * distill - mean_b mean_k Q_k(s, clip(mu(s, eps)))
//                 (optionally normalised by stop_grad(1 / mean |Q|))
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
class FqlAgent {
 public:
  explicit FqlAgent(const AgentOptions& options);

  const AgentOptions& options() const { return o_; }
  const char* name() const { return "fql"; }
  Status TrainStep(const BatchView<T>& batch, StepMetrics& metrics);
  void Act(const T* obs, int rows, T* actions);
  std::vector<StateTensorT<T>> State();
  std::vector<std::pair<std::string, std::int64_t*>> Counters();
  Rng& rng() { return rng_; }
  double MacsPerStep() const;
  // Its networks and the last TrainStep's draws, for a step trace (learner/step_trace.h).
  void AppendTrace(TraceParts<T>& out);

  // Every loss and gradient of a step from the current parameters, without updating them
  // (TrainStep = this + the Adam steps + Polyak). Public for the finite-difference tests.
  Status ComputeGradients(const BatchView<T>& batch, StepMetrics& metrics);
  nn::Mlp<T>& critic(int k) { return critics_[k]; }
  FlowActor<T>& actor() { return actor_; }

  // Mean over the ensemble of Q(s, a) for `rows` pairs (inspection and tests).
  void QValues(const T* obs, const T* actions, int rows, T* q);

 private:
  AgentOptions o_;
  Rng rng_;
  std::vector<nn::Mlp<T>> critics_;
  std::vector<nn::Mlp<T>> targets_;
  std::vector<nn::Adam<T>> critic_adams_;
  std::vector<nn::MlpWorkspace<T>> critic_ws_;
  nn::InferenceWorkspace<T> infer_ws_;
  FlowActor<T> actor_;
  AlignedBuffer<T> sa_, next_sa_, next_eps_input_, next_action_, q_target_, y_, q_grad_, pi_sa_,
      dq_dinput_, dq_da_, q_pi_, ones_;
};

extern template class FqlAgent<float>;
extern template class FqlAgent<double>;

}  // namespace dfc::learner
