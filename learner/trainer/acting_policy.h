// The one way to act with a trained agent in-process (`dfc eval`, `dfc train`'s evaluation
// (TrainEval), `dfc report`, `dfc inspect --rollouts`): the network the actors would build from
// the agent's published weights (learner/policy_export.h -> actor/learned_policy.h), so that a
// checkpoint of any agent (FQL's one-step actor, SAC's Gaussian) acts the same everywhere.
//
// Thread-safety: as the agent's (reads its live parameters).
#pragma once

#include <memory>

#include "actor/learned_policy.h"
#include "common/status.h"
#include "learner/agents/agent.h"

namespace dfc::learner {

// A fresh policy for the agent's acting network, holding its current weights.
StatusOr<std::unique_ptr<actor::LearnedPolicy>> MakeActingPolicy(Agent& agent);

// Copies the agent's current weights into `policy` (one MakeActingPolicy built for it).
Status RefreshActingPolicy(Agent& agent, actor::LearnedPolicy& policy);

}  // namespace dfc::learner
