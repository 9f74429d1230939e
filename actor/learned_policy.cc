#include "actor/learned_policy.h"

#include "actor/gaussian_policy.h"
#include "actor/one_step_policy.h"

namespace dfc::actor {

nn::MlpSpec LearnedPolicySpec(PolicyKind kind, int obs_dim, int action_dim,
                              const std::vector<int>& hidden, bool layer_norm) {
  return {.input_dim = PolicyInputDim(kind, obs_dim, action_dim),
          .hidden = hidden,
          .output_dim = PolicyOutputDim(kind, action_dim),
          .layer_norm = layer_norm};
}

std::unique_ptr<LearnedPolicy> MakeLearnedPolicy(PolicyKind kind, int obs_dim, int action_dim,
                                                 const std::vector<int>& hidden, bool layer_norm,
                                                 nn::MatmulPrecision precision) {
  nn::MlpSpec spec = LearnedPolicySpec(kind, obs_dim, action_dim, hidden, layer_norm);
  if (kind == PolicyKind::kGaussian) {
    return std::make_unique<GaussianPolicy>(obs_dim, action_dim, std::move(spec));
  }
  return std::make_unique<OneStepPolicy>(obs_dim, action_dim, std::move(spec), precision);
}

}  // namespace dfc::actor
