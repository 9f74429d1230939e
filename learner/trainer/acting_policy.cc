#include "learner/trainer/acting_policy.h"

#include "learner/policy_export.h"

namespace dfc::learner {

StatusOr<std::unique_ptr<actor::LearnedPolicy>> MakeActingPolicy(Agent& agent) {
  DFC_ASSIGN_OR_RETURN(ExportedPolicy e, ExportPolicy(agent));
  const AgentOptions& o = agent.options();
  std::unique_ptr<actor::LearnedPolicy> policy =
      actor::MakeLearnedPolicy(e.kind, o.obs_dim, o.action_dim, e.spec.hidden, e.spec.layer_norm,
                               o.matmul_precision);  // the actors' precision
  DFC_RETURN_IF_ERROR(policy->SetWeights(e.weights.data(), e.weights.size()));
  return policy;
}

Status RefreshActingPolicy(Agent& agent, actor::LearnedPolicy& policy) {
  DFC_ASSIGN_OR_RETURN(ExportedPolicy e, ExportPolicy(agent));
  if (e.kind != policy.kind()) {
    return Status::Error(std::string("the agent acts with a ") + PolicyKindName(e.kind) +
                         " policy, this one is " + PolicyKindName(policy.kind()));
  }
  return policy.SetWeights(e.weights.data(), e.weights.size());
}

}  // namespace dfc::learner
