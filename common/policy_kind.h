// PolicyKind: which acting network a set of policy weights is for. The learner says it on every
// weights message (idl/dfc.idl, PolicyWeights.policy_kind) and the actors, `dfc eval` and
// `dfc train`'s evaluation build that network from it (actor/learned_policy.h):
//   kOneStep   FQL's one-step policy mu_omega: an MLP of [s | eps] -> a, clipped to [-1, 1]
//              (fql, dfc, fc, dc: every agent built on FQL's actor)
//   kGaussian  SAC's squashed Gaussian: an MLP of s -> [mu | log_std], a = tanh(mu + std eps)
// Plain values and functions; safe to use from any thread.
#pragma once

#include <cstdint>
#include <string>

namespace dfc {

enum class PolicyKind : std::uint32_t { kOneStep = 0, kGaussian = 1 };

inline const char* PolicyKindName(PolicyKind kind) {
  return kind == PolicyKind::kGaussian ? "gaussian" : "one-step";
}

// The acting network of the agent named `agent` (fql | dfc | fc | dc | sac).
inline PolicyKind PolicyKindOfAgent(const std::string& agent) {
  return agent == "sac" ? PolicyKind::kGaussian : PolicyKind::kOneStep;
}

// The acting network's output width for `action_dim` actions.
inline int PolicyOutputDim(PolicyKind kind, int action_dim) {
  return kind == PolicyKind::kGaussian ? 2 * action_dim : action_dim;
}

// The acting network's input width.
inline int PolicyInputDim(PolicyKind kind, int obs_dim, int action_dim) {
  return kind == PolicyKind::kGaussian ? obs_dim : obs_dim + action_dim;
}

}  // namespace dfc
