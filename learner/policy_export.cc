#include "learner/policy_export.h"

#include <string>

namespace dfc::learner {

PolicyKind ActingPolicyKind(const AgentOptions& o) { return PolicyKindOfAgent(o.agent); }

nn::MlpSpec ActingPolicySpec(const AgentOptions& o) {
  const PolicyKind kind = ActingPolicyKind(o);
  return {.input_dim = PolicyInputDim(kind, o.obs_dim, o.action_dim),
          .hidden = o.hidden,
          .output_dim = PolicyOutputDim(kind, o.action_dim),
          .layer_norm = o.actor_layer_norm};
}

StatusOr<ExportedPolicy> ExportPolicy(Agent& agent) {
  const AgentOptions& o = agent.options();
  const PolicyKind kind = ActingPolicyKind(o);
  const char* tensor = kind == PolicyKind::kGaussian ? kGaussianPolicyTensor : kOneStepPolicyTensor;
  for (const StateTensor& t : agent.State()) {
    if (t.name == tensor) {
      return ExportedPolicy{.kind = kind,
                            .spec = ActingPolicySpec(o),
                            .weights = std::span<const float>(t.data, t.size)};
    }
  }
  return Status::Error(std::string("agent ") + agent.name() + " has no tensor " + tensor);
}

}  // namespace dfc::learner
