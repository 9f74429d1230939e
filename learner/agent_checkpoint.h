// Agent checkpoints: everything a run needs to continue exactly (every network, target network and
// Adam moment of the agent, the Adam step counters, the agent's and the sampler's RNG streams, and
// the effective config as text, the matmul precision and kernel set that ran), in the
// common/checkpoint format.
#pragma once

#include <memory>
#include <string>

#include "common/checkpoint/checkpoint.pb.h"
#include "common/rng.h"
#include "common/status.h"
#include "learner/agents/agent.h"
#include "learner/config.pb.h"

namespace dfc::learner {

checkpoint::Checkpoint MakeCheckpoint(Agent& agent, const Rng& sampler,
                                      const std::string& config_text, std::int64_t step);

// Restores into an agent built with the checkpoint's config (names and sizes must match).
Status RestoreCheckpoint(const checkpoint::Checkpoint& ckpt, Agent& agent, Rng& sampler);

// An agent rebuilt from a checkpoint file or run directory: its config, then its state.
struct LoadedAgent {
  RunConfig config;
  std::unique_ptr<Agent> agent;
  std::int64_t step = 0;
  std::string path;  // the checkpoint file read
};
// The dims come from the checkpoint (counters env/obs_dim, env/action_dim).
StatusOr<LoadedAgent> LoadAgent(const std::string& checkpoint_or_run_dir);

}  // namespace dfc::learner
