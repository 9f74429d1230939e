// ActorPhase: the actor's part of a DFC, FC or DC step — FlowActor's BC flow loss and
// distillation target, a_pi = clip(mu(s, eps)), the critic's value of a_pi and its gradient, and
// the one-step policy's backward:
//
//   actor loss = bc_flow + alpha * distill - lam * Q(s, a_pi)
//
// `Critic` is the part whose value the actor maximises: MainCritic (DFC, DC) or FlowCritic
// (FC), through QGradient(obs, a_pi, rng, &lam) and dq_da(). Leaves the gradients in the actor's
// networks; returns the actor loss and appends bc_flow_loss, distill_loss and q_pi_mean.
#pragma once

#include "common/rng.h"
#include "learner/agents/agent.h"
#include "learner/agents/flow_actor.h"

namespace dfc::learner {

template <typename T, typename Critic>
double ActorPhase(FlowActor<T>& actor, Critic& critic, const BatchView<T>& batch, double alpha,
                  Rng& rng, StepMetrics& metrics) {
  const double bc_loss = actor.ComputeBcFlowGrad(batch.observations, batch.actions, rng);
  actor.ComputeDistillTarget(batch.observations, rng);
  const T* a_pi = actor.ForwardOneStep(batch.observations);
  double q_scale = 1;
  const double q_pi = critic.QGradient(batch.observations, a_pi, rng, &q_scale);
  const double distill = actor.BackwardOneStep(critic.dq_da());
  metrics.emplace_back("bc_flow_loss", bc_loss);
  metrics.emplace_back("distill_loss", distill);
  metrics.emplace_back("q_pi_mean", q_pi);
  return bc_loss + alpha * distill - q_scale * q_pi;
}

}  // namespace dfc::learner
