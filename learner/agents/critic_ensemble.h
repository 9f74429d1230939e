// CriticEnsemble: FQL's critics — num_critics scalar Q(s, a) networks (critic MLPs), each with
// its EMA target and Adam (critic_lr), and the buffers of their phases:
//
//   QTermGradient(s, a_pi)   the actor's value: the ensemble mean Q(s, a_pi), averaged over the
//                            batch, through the frozen (pre-update) critics; dq_da() gets
//                            dLoss/da_pi of -lam Q (lam = FQL's normalisation, else 1). It reads
//                            parameters only, so it may come before Gradients
//   QMinTermGradient(s, a)   SAC's actor value: mean_b min_k Q_k(s_b, a_b) through the frozen
//                            critics, each row's gradient through its smallest member only;
//                            dq_da() gets d(-mean_b min_k Q)/da
//   Gradients(batch, a'[, c]) y = r + gamma * mask * (agg_k Qtarget_k(s', a') + c) (agg: min or
//                            mean; c per row, SAC's -alpha log pi(a'|s'), else 0), the mean of
//                            the members' MSEs; gradients left in the critics
//   TryAdamStep()            each member's Adam step, undoable (UndoStep) until the agent's
//                            step commits (CommitStep)
//   UpdateTargets()          each member's EMA (target_tau), only after the commit
//
// Owns every buffer for the batch size: no phase allocates. Thread-safety: none (FQL runs the
// two phases on one thread, beside the actor's work on another).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "learner/agents/agent.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T>
class CriticEnsemble {
 public:
  explicit CriticEnsemble(const AgentOptions& options);

  // Returns mean_b Q(s_b, a_pi_b); *q_scale gets lam.
  double QTermGradient(const T* obs, const T* a_pi, T* q_scale);
  const T* dq_da() const { return dq_da_.data(); }
  double QMinTermGradient(const T* obs, const T* a_pi);
  // Returns the critic loss; *q_mean: the members' mean Q(s, a) on the batch. `next_bonus`
  // (rows; may be null) is added to the aggregated target value of each row.
  double Gradients(const BatchView<T>& batch, const T* next_action, double* q_mean,
                   const T* next_bonus = nullptr);
  // nullptr, or the checkpoint name of the first member with a non-finite gradient (the members
  // after it are not stepped).
  const char* TryAdamStep();
  void UndoStep();
  void CommitStep();
  void UpdateTargets();
  // Tests: sets one gradient element of the member stepped last to value.
  void PoisonGradientForTesting(T value);

  // The ensemble mean Q(s, a) for `rows` pairs (rows <= the batch size).
  void QValues(const T* obs, const T* actions, int rows, T* q);

  nn::Mlp<T>& critic(int k) { return critics_[k]; }
  void AppendState(std::vector<StateTensorT<T>>& out);
  void AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out);
  void AppendTrace(TraceParts<T>& out);
  // Per member and batch row: the target forward, forward + backward (3x), the actor's Q term
  // (forward + input-only backward, 2x).
  double MacsPerStep() const;

 private:
  AgentOptions o_;
  std::vector<nn::Mlp<T>> critics_;
  std::vector<nn::Mlp<T>> targets_;
  std::vector<nn::Adam<T>> adams_;
  std::vector<std::string> names_;  // critic<k>, for errors
  std::vector<nn::MlpWorkspace<T>> ws_;
  nn::InferenceWorkspace<T> infer_ws_;
  AlignedBuffer<T> sa_, next_sa_, q_target_, y_, q_grad_, pi_sa_, dq_dinput_, dq_da_, q_pi_, ones_;
  AlignedBuffer<int> argmin_;  // QMinTermGradient: the smallest member per row
};

extern template class CriticEnsemble<float>;
extern template class CriticEnsemble<double>;

}  // namespace dfc::learner
