// What the learner hands to processes that only act (actors, `dfc eval`): the one-step policy
// mu_omega's network spec and its flat weights, in nn::Mlp's parameter layout, so that
// actor::OneStepPolicy rebuilds the same network. Every agent (FQL, DFC, FC, DC) shares FQL's
// actor, whose one-step weights are the state tensor "actor/one_step/params".
//
// Thread-safety: as the agent's (the view aliases the agent's live parameters).
#pragma once

#include <span>

#include "common/nn/mlp.h"
#include "common/status.h"
#include "learner/agents/agent.h"

namespace dfc::learner {

inline constexpr char kOneStepPolicyTensor[] = "actor/one_step/params";

// [s | eps] -> action, the actor's hidden widths, no LayerNorm unless the config asks.
nn::MlpSpec OneStepPolicySpec(const AgentOptions& options);

// The live weights of the agent's one-step policy (valid while the agent lives; they change with
// every TrainStep).
StatusOr<std::span<const float>> OneStepPolicyWeights(Agent& agent);

}  // namespace dfc::learner
