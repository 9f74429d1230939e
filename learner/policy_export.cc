#include "learner/policy_export.h"

#include <string>

namespace dfc::learner {

nn::MlpSpec OneStepPolicySpec(const AgentOptions& o) {
  return {.input_dim = o.obs_dim + o.action_dim,
          .hidden = o.hidden,
          .output_dim = o.action_dim,
          .layer_norm = o.actor_layer_norm};
}

StatusOr<std::span<const float>> OneStepPolicyWeights(Agent& agent) {
  for (const StateTensor& t : agent.State()) {
    if (t.name == kOneStepPolicyTensor) return std::span<const float>(t.data, t.size);
  }
  return Status::Error(std::string("agent ") + agent.name() + " has no tensor " +
                       kOneStepPolicyTensor);
}

}  // namespace dfc::learner
