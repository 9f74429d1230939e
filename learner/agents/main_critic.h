// MainCritic: the one-step distributional main critic of DFC and DC (docs/readings.md), in both
// readings: "noise" Z(s, a, xi) -> 1 over B * M rows (one row per sample, xi ~ N(0, 1)), or
// "quantile_head" Z(s, a) -> M over B rows (the M quantile midpoints). Owns the network, its Adam
// (critic_lr), optionally an EMA target (DC bootstraps from it; DFC from its flow critic), and
// the buffers of its phases:
//
//   BellmanSamples(batch, a')   DC only (with_target): z'_j = Ztarget(s', a', xi~_j), or the
//                               target's j-th output; z~_j = r + gamma * mask * z'_j. The noise is
//                               drawn for the head too, so both readings see one RNG stream
//   Gradients(batch, z~)        the quantile Huber loss of the M outputs (noise: sorted
//                               ascending) against z~ (huber_kappa); draws xi; gradients left in
//                               net()
//   TryAdamStep, UndoStep,      the update, undoable until the agent's step commits, and the EMA
//   CommitStep, UpdateTarget    (target_tau), only after the commit
//   QGradient(s, a_pi)          the actor's value (1/M) sum_i Z(s, a_pi, xi_i) with the xi_i of
//                               Gradients, through the frozen critic, and dLoss/da_pi
//
// Owns every buffer for the batch size: no phase allocates. Thread-safety: none.
#pragma once

#include <cstdint>
#include <optional>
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
class MainCritic {
 public:
  MainCritic(const AgentOptions& options, bool with_target);

  // Returns the mean Bellman sample (with_target only). next_action: B x A.
  double BellmanSamples(const BatchView<T>& batch, const T* next_action, Rng& rng);
  // Returns the quantile Huber loss against `targets` (B x M); *mean: the outputs' mean.
  double Gradients(const BatchView<T>& batch, const T* targets, Rng& rng, double* mean);
  // The undoable Adam step (nn::Adam::TryStep): nullptr, or "main_critic" when a gradient is not
  // finite. UndoStep restores the network and its Adam bitwise (if stepped), CommitStep keeps it.
  const char* TryAdamStep() {
    return adam_.TryStep(net_.params(), net_.grads()) ? nullptr : "main_critic";
  }
  void UndoStep() { adam_.Undo(net_.params()); }
  void CommitStep() { adam_.Commit(); }
  // Tests: sets one gradient element to value.
  void PoisonGradientForTesting(T value) { net_.grads()[net_.grads().size() / 2] = value; }
  void UpdateTarget();

  // Returns Q(s, a_pi); dq_da() then holds dLoss/da_pi of the loss term -lam Q (B x A), lam in
  // *q_scale (normalize_q_loss, else 1). Uses the xi of the last Gradients; draws nothing.
  double QGradient(const T* obs, const T* a_pi, Rng& rng, double* q_scale);
  const T* dq_da() const { return dq_da_.data(); }

  // M samples (noise: fresh xi) or the M quantiles of the online network at one (s, a),
  // ascending.
  void ReturnSamples(const T* obs, const T* action, Rng& rng, T* sorted);

  const T* bellman_samples() const { return z_tilde_.data(); }  // B x M (with_target)
  nn::Mlp<T>& net() { return net_; }
  nn::Mlp<T>& target() { return *target_; }  // with_target only
  void AppendState(std::vector<StateTensorT<T>>& out);
  void AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out);
  // The network (with its target), xi_tilde (with_target) and xi.
  void AppendTrace(TraceParts<T>& out);
  // Training forward + backward and the actor's Q term (+ the target's forward).
  double MacsPerStep() const;

 private:
  // Noise: row (b, i) = [s_b | a_b | xi_bi]; quantile head: row b = [s_b | a_b].
  void Input(const T* obs, const T* actions, const T* xi, int batch, T* input) const;

  AgentOptions o_;
  int M_;
  long BM_;
  int rows_;  // rows of one batch's forward: B (head) or B * M (noise)
  bool with_target_;
  nn::Mlp<T> net_;
  std::optional<nn::Mlp<T>> target_;  // its EMA (with_target)
  nn::Adam<T> adam_;
  nn::MlpWorkspace<T> ws_;
  nn::InferenceWorkspace<T> target_ws_;
  AlignedBuffer<T> xi_tilde_, target_input_, z_next_, z_tilde_;
  AlignedBuffer<T> xi_, input_, grad_, pi_input_, dq_dinput_, dq_da_, q_grad_;
  AlignedBuffer<int> order_;
};

extern template class MainCritic<float>;
extern template class MainCritic<double>;

}  // namespace dfc::learner
