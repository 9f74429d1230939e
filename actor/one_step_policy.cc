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
  return SetPolicyWeights(net_, weights, count);
}

void OneStepPolicy::set_matmul_precision(nn::MatmulPrecision requested) {
  if (nn::EffectivePrecision(requested) == ws_.precision()) return;
  ws_ = net_.MakeInferenceWorkspace(1, nn::MatmulAlgorithm::kClassic, requested);
}

void OneStepPolicy::Act(const float* obs, float* action, Rng& rng) {
  std::memcpy(input_.data(), obs, sizeof(float) * obs_dim_);
  // The same draws, in the same order, as the learner's FlowActor::Act (FillNormal).
  for (int d = 0; d < action_dim_; ++d) input_[obs_dim_ + d] = static_cast<float>(rng.Normal());
  net_.Infer(input_.data(), 1, action, ws_);
  for (int d = 0; d < action_dim_; ++d) action[d] = std::clamp(action[d], -1.0f, 1.0f);
}

}  // namespace dfc::actor
