#include "actor/one_step_policy.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "actor/policy_weights.h"
#include "common/check.h"

namespace dfc::actor {

OneStepPolicy::OneStepPolicy(int obs_dim, int action_dim, nn::MlpSpec spec,
                             nn::MatmulPrecision precision)
    : obs_dim_(obs_dim),
      action_dim_(action_dim),
      net_(std::move(spec), /*seed=*/0),
      ws_(net_.MakeInferenceWorkspace(1, nn::MatmulAlgorithm::kClassic, precision)),
      input_(static_cast<std::size_t>(obs_dim + action_dim)) {
  DFC_CHECK(net_.spec().input_dim == obs_dim + action_dim && net_.spec().output_dim == action_dim)
      << "OneStepPolicy: spec " << net_.spec().DebugString() << " does not map [s | eps] ("
      << obs_dim << " + " << action_dim << ") to " << action_dim << " actions";
}

Status OneStepPolicy::SetWeights(const float* weights, std::size_t count) {
  DFC_RETURN_IF_ERROR(SetPolicyWeights(net_, weights, count));
  Repack();
  return Status::Ok();
}

void OneStepPolicy::set_matmul_precision(nn::MatmulPrecision requested) {
  if (nn::EffectivePrecision(requested) == ws_.precision()) return;
  ws_ = net_.MakeInferenceWorkspace(1, nn::MatmulAlgorithm::kClassic, requested);
  Repack();
}

// bf16: the kernels are packed once per weights update, not per action: on one row packing costs
// ~10x the product (docs/performance.md, "bf16 inference"), and InferPacked gives Infer's bits.
// fp32 keeps Infer's few-row path, which packs nothing (and is what the learner's Act runs).
void OneStepPolicy::Repack() {
  if (ws_.precision() == nn::MatmulPrecision::kBf16Inference) net_.PackForInference(ws_);
}

void OneStepPolicy::Act(const float* obs, float* action, Rng& rng) {
  std::memcpy(input_.data(), obs, sizeof(float) * obs_dim_);
  // The same draws, in the same order, as the learner's FlowActor::Act (FillNormal).
  for (int d = 0; d < action_dim_; ++d) input_[obs_dim_ + d] = static_cast<float>(rng.Normal());
  if (ws_.precision() == nn::MatmulPrecision::kBf16Inference) {
    net_.InferPacked(input_.data(), 1, action, ws_);
  } else {
    net_.Infer(input_.data(), 1, action, ws_);
  }
  for (int d = 0; d < action_dim_; ++d) action[d] = std::clamp(action[d], -1.0f, 1.0f);
}

}  // namespace dfc::actor
