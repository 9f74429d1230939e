// GaussianPolicy: SAC's acting half for processes that hold only the actor's weights: an MLP of
// the observation with 2 x action_dim outputs [mu | log_std], squashed by
// nn::TanhGaussian (common/nn/tanh_gaussian.h; docs/readings.md, "SAC"):
// a = tanh(mu + exp(clamp(log_std)) eps) with a fresh eps ~ N(0, I) per call when exploring, or
// the mode tanh(mu) when deterministic (evaluation). The same weights and noise stream give the
// learner's own samples, as both go through TanhGaussian.
//
// Owns the network, an output row and an inference workspace: Act allocates nothing.
// Thread-safety: none; SetWeights and Act from one thread.
#pragma once

#include <cstddef>

#include "actor/learned_policy.h"
#include "common/aligned_buffer.h"
#include "common/nn/mlp.h"
#include "common/status.h"

namespace dfc::actor {

class GaussianPolicy final : public LearnedPolicy {
 public:
  // spec.input_dim must be obs_dim and spec.output_dim 2 x action_dim.
  GaussianPolicy(int obs_dim, int action_dim, nn::MlpSpec spec);

  int obs_dim() const override { return obs_dim_; }
  int action_dim() const override { return action_dim_; }
  PolicyKind kind() const override { return PolicyKind::kGaussian; }
  std::size_t weight_count() const override { return net_.params().size(); }
  const nn::MlpSpec& spec() const override { return net_.spec(); }

  // Replaces the weights (nn::Mlp's flat layout for this spec). Refuses a buffer of the wrong
  // size or with non-finite values, keeping the old weights.
  Status SetWeights(const float* weights, std::size_t count) override;
  // Sampling (exploring) or the mode (deterministic) from now on; sampling by default.
  void set_deterministic(bool deterministic) override { deterministic_ = deterministic; }
  void Act(const float* obs, float* action, Rng& rng) override;

 private:
  int obs_dim_;
  int action_dim_;
  bool deterministic_ = false;
  nn::Mlp<float> net_;
  nn::InferenceWorkspace<float> ws_;
  AlignedBuffer<float> head_, eps_, pre_, log_prob_;
};

}  // namespace dfc::actor
