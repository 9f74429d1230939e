// OneStepPolicy: the acting half of FQL / DFC's actor, a = clip(mu_omega(s, eps), -1, 1) with a
// fresh eps ~ N(0, I) per call (docs/readings.md F5), for processes that hold only the policy's
// weights (actors, evaluation). The network layout is the learner's: an MLP on [s | eps]
// (learner/policy_export.h gives the spec and the flat weights of a trained agent), so the same
// weights and the same noise stream give the learner's own Act results bit for bit.
//
// Owns the network, a one-row input buffer and an inference workspace (in the run's
// matmul_precision: bf16_inference gives the learner's bf16 Act, not its fp32 one): Act
// allocates nothing.
// Thread-safety: none; SetWeights and Act from one thread.
#pragma once

#include <cstddef>
#include <cstdint>

#include "actor/learned_policy.h"
#include "common/aligned_buffer.h"
#include "common/nn/mlp.h"
#include "common/status.h"

namespace dfc::actor {

class OneStepPolicy final : public LearnedPolicy {
 public:
  // spec.input_dim must be obs_dim + action_dim and spec.output_dim action_dim.
  // precision: the run's matmul_precision (the forward's products; see LearnedPolicy).
  OneStepPolicy(int obs_dim, int action_dim, nn::MlpSpec spec,
                nn::MatmulPrecision precision = nn::MatmulPrecision::kFp32);

  int obs_dim() const override { return obs_dim_; }
  int action_dim() const override { return action_dim_; }
  PolicyKind kind() const override { return PolicyKind::kOneStep; }
  std::size_t weight_count() const override { return net_.params().size(); }
  const nn::MlpSpec& spec() const override { return net_.spec(); }

  // Replaces the weights (the flat parameter layout of nn::Mlp for this spec). Refuses a
  // buffer of the wrong size or with non-finite values, keeping the old weights.
  Status SetWeights(const float* weights, std::size_t count) override;
  void Act(const float* obs, float* action, Rng& rng) override;
  void set_matmul_precision(nn::MatmulPrecision requested) override;
  nn::MatmulPrecision matmul_precision() const override { return ws_.precision(); }

 private:
  int obs_dim_;
  int action_dim_;
  nn::Mlp<float> net_;
  void Repack();  // bf16: packs the kernels for InferPacked (after every weights change)

  nn::InferenceWorkspace<float> ws_;
  AlignedBuffer<float> input_;
};

}  // namespace dfc::actor
