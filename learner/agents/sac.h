// SacAgent: soft actor-critic as FQL's and OGBench's SAC (docs/readings.md, "SAC"): a squashed
// Gaussian actor (an MLP of s to [mu | log_std], nn::TanhGaussian), twin critics with LayerNorm
// and EMA targets (CriticEnsemble, num_critics members), and a learned temperature. One step
// computes every loss and gradient from the same pre-update parameters, checks every metric, then
// takes the Adam steps (undoable: a non-finite gradient undoes them all and restores the random
// stream, docs/architecture.md "A failed step changes nothing"), commits them and takes the
// Polyak update:
//   a' ~ pi(s'), y = r + gamma * mask * (min_k Qtarget_k(s', a') - alpha log pi(a'|s'))
//   critic loss      = mean_{k, b} (Q_k(s, a) - y)^2
//   actor loss       = mean_b (alpha log pi(a_b|s_b) - min_k Q_k(s_b, a_b)),  a_b ~ pi(s_b),
//                      through the frozen critics
//   temperature loss = alpha (-mean_b log pi(a_b|s_b) - target),  target = -0.5 |A|
// The actor's last layer starts at a tenth of Glorot's scale (variance scale 0.01, as there).
// Act samples from the policy. Its acting network is exported as PolicyKind::kGaussian
// (learner/policy_export.h), which actors, `dfc eval` and `dfc train`'s evaluation run as
// actor::GaussianPolicy; `dfc launch --agent sac` without a dataset trains it online from scratch.
//
// Owns every network, optimizer and buffer for its batch size: TrainStep allocates nothing.
// Thread-safety: none.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "common/nn/tanh_gaussian.h"
#include "common/rng.h"
#include "learner/agents/agent.h"
#include "learner/agents/critic_ensemble.h"
#include "learner/agents/failed_step.h"

namespace dfc::learner {

template <typename T>
class SacAgent {
 public:
  explicit SacAgent(const AgentOptions& options);

  const char* name() const { return "sac"; }
  Status TrainStep(const BatchView<T>& batch, StepMetrics& metrics);
  // Every gradient of a step without updating anything. The noise of the next actions and of
  // the actor's actions is drawn from rng() unless given (batch x action_dim each; for tests).
  Status ComputeGradients(const BatchView<T>& batch, StepMetrics& metrics,
                          const T* next_eps = nullptr, const T* eps = nullptr);
  // The actor loss at the current parameters for the given noise (forward only; for tests).
  double ActorLoss(const BatchView<T>& batch, const T* eps);
  // The critic loss for the given next-action noise (forward only; for tests).
  double CriticLoss(const BatchView<T>& batch, const T* next_eps);

  // The test seam (failed_step.h): the next steps meet `fault` (critic_loss, actor_loss or
  // alpha_loss); StepFault{} clears it.
  void set_fault_for_testing(const StepFault& fault) { fault_ = fault; }

  // a ~ pi(s) for rows <= the batch size.
  void Act(const T* obs, int rows, T* actions);

  std::vector<StateTensorT<T>> State();
  std::vector<std::pair<std::string, std::int64_t*>> Counters();
  Rng& rng() { return rng_; }
  double MacsPerStep() const;
  const AgentOptions& options() const { return o_; }
  ReturnDistribution Inspect(const T* obs, const T* action);

  nn::Mlp<T>& actor() { return actor_; }
  CriticEnsemble<T>& critics() { return critics_; }
  double alpha() const { return std::exp(static_cast<double>(log_alpha_[0])); }
  T* log_alpha() { return log_alpha_.data(); }
  const T* log_alpha_grad() const { return log_alpha_grad_.data(); }
  double target_entropy() const { return -o_.target_entropy_multiplier * o_.action_dim; }

 private:
  void FillNormal(T* out, std::size_t n);
  // ComputeGradients without the check: the metrics, in their order.
  void Losses(const BatchView<T>& batch, StepMetrics& metrics, const T* next_eps, const T* eps);
  // Undoes every part stepped this step and restores the random stream; returns `error`.
  Status UndoStep(std::string error);

  AgentOptions o_;
  Rng rng_;
  Rng rng_at_step_;  // rng_ at the start of TrainStep
  StepFault fault_;
  nn::Mlp<T> actor_;
  nn::Adam<T> actor_adam_;
  nn::MlpWorkspace<T> actor_ws_;
  nn::InferenceWorkspace<T> actor_infer_ws_;
  CriticEnsemble<T> critics_;
  AlignedBuffer<T> log_alpha_, log_alpha_grad_;
  nn::Adam<T> alpha_adam_;
  AlignedBuffer<T> head_, eps_, pre_, action_, log_prob_;
  AlignedBuffer<T> next_head_, next_eps_, next_pre_, next_action_, next_log_prob_, bonus_;
  AlignedBuffer<T> dl_dlogp_, dl_dhead_, q_;
};

extern template class SacAgent<float>;
extern template class SacAgent<double>;

}  // namespace dfc::learner
