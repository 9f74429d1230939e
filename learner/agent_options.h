// AgentOptionsFromConfig: the bridge from the run configuration (learner/config.proto: what a user
// writes and overrides) to the agents' plain options struct, given the dataset's dims.
#pragma once

#include "learner/agents/agent.h"
#include "learner/config.pb.h"

namespace dfc::learner {

AgentOptions AgentOptionsFromConfig(const RunConfig& config, int obs_dim, int action_dim);

}  // namespace dfc::learner
