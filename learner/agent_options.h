// AgentOptionsFromConfig: the bridge from the run configuration (learner/config.proto: what a user
// writes and overrides) to the agents' plain options struct, given the dataset's dims.
#pragma once

#include <string>

#include "learner/agents/agent.h"
#include "learner/config.pb.h"

namespace dfc::learner {

AgentOptions AgentOptionsFromConfig(const RunConfig& config, int obs_dim, int action_dim);

// The std delta of the Gaussian noise actors add while collecting online: agent.exploration_noise
// when it is >= 0, else the agent's default: 0 for fql and sac (their policies sample their own
// noise), 0.3 (the DFC table's delta) for dfc, fc and dc (learner/config.proto).
double ExplorationNoise(const AgentConfig& agent);
// Where ExplorationNoise's value comes from, for logs: "config exploration_noise" or "the default
// for fql".
std::string ExplorationNoiseSource(const AgentConfig& agent);

// The default above, by agent name.
inline constexpr double kDfcExplorationNoise = 0.3;

}  // namespace dfc::learner
