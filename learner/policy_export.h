// What the learner hands to processes that only act (actors, `dfc eval`, `dfc train`'s
// evaluation): the acting network's kind (common/policy_kind.h), its spec and its flat weights in
// nn::Mlp's parameter layout, so that actor::MakeLearnedPolicy rebuilds the same network.
//   fql, dfc, fc, dc  FQL's one-step policy mu_omega, state tensor "actor/one_step/params"
//   sac               the squashed Gaussian actor, state tensor "actor/gaussian/params"
//
// Thread-safety: as the agent's (the view aliases the agent's live parameters).
#pragma once

#include <span>

#include "common/nn/mlp.h"
#include "common/policy_kind.h"
#include "common/status.h"
#include "learner/agents/agent.h"

namespace dfc::learner {

inline constexpr char kOneStepPolicyTensor[] = "actor/one_step/params";
inline constexpr char kGaussianPolicyTensor[] = "actor/gaussian/params";

// The acting network of an agent with these options: its kind and its spec (the actor's hidden
// widths; LayerNorm only when the config asks).
PolicyKind ActingPolicyKind(const AgentOptions& options);
nn::MlpSpec ActingPolicySpec(const AgentOptions& options);

struct ExportedPolicy {
  PolicyKind kind = PolicyKind::kOneStep;
  nn::MlpSpec spec;
  std::span<const float> weights;  // the agent's live parameters: they change every TrainStep
};

// The agent's acting network and its live weights (valid while the agent lives).
StatusOr<ExportedPolicy> ExportPolicy(Agent& agent);

}  // namespace dfc::learner
