// FqlAgent: Flow Q-Learning as published (seohongpark/fql agents/fql.py; docs/readings.md F2-F4):
// a critic ensemble Q_k(s, a) (num_critics members, LayerNorm) with an EMA target, and FlowActor.
// One step computes every loss and gradient from the same pre-update parameters, checks every
// metric, then takes the (undoable) Adam steps, commits them and takes the Polyak update:
//   a' = clip(mu(s', eps')), y = r + gamma * mask * agg_k Qtarget_k(s', a')  (agg: mean or min)
//   critic loss = mean_{k, b} (Q_k(s, a) - y)^2
//   actor loss  = bc_flow + alpha * distill - mean_b mean_k Q_k(s, clip(mu(s, eps)))
//                 (optionally normalised by stop_grad(1 / mean |Q|))
// Not thread-safe; TrainStep allocates nothing.
#pragma once

#include <tuple>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "learner/agents/actor_critic_agent.h"
#include "learner/agents/agent.h"
#include "learner/agents/critic_ensemble.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T>
class FqlAgent : public ActorCriticAgent<T, FqlAgent<T>> {
 public:
  explicit FqlAgent(const AgentOptions& options);

  const char* name() const { return "fql"; }
  Status TrainStep(const BatchView<T>& batch, StepMetrics& metrics);

  // Every loss and gradient of a step from the current parameters, without updating them
  // (TrainStep = this + the Adam steps + Polyak); an error names a non-finite metric. Public for
  // the finite-difference tests.
  Status ComputeGradients(const BatchView<T>& batch, StepMetrics& metrics);
  nn::Mlp<T>& critic(int k) { return critics_.critic(k); }

  // Mean over the ensemble of Q(s, a) for `rows` pairs (inspection and tests).
  void QValues(const T* obs, const T* actions, int rows, T* q);
  // FQL's critics are scalar: no distribution, the value is the ensemble mean.
  ReturnDistribution Inspect(const T* obs, const T* action);

 private:
  DFC_AGENT_PARTS(FqlAgent, critics_)
  // ComputeGradients without the check: the metrics, in their order.
  void Losses(const BatchView<T>& batch, StepMetrics& metrics);

  CriticEnsemble<T> critics_;
};

extern template class FqlAgent<float>;
extern template class FqlAgent<double>;

}  // namespace dfc::learner
