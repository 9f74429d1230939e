// Episodes of a policy in an env: the one loop actors (online collection, evaluation requests),
// `dfc eval` and the env benchmark share.
//
// Exploration: with noise > 0 each action is clip(policy action + N(0, noise^2)) (the delta of
// docs/readings.md A5; 0 for evaluation). An episode's success is whether any step succeeded
// (OGBench: the episode terminates on success); its return is the undiscounted sum of rewards.
//
// Thread-safety: the functions are reentrant; the env, policy and rng belong to the caller.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "actor/envs/env.h"
#include "actor/policy.h"
#include "common/episodes.h"
#include "common/rng.h"

namespace dfc::actor {

struct EpisodeResult {
  double episode_return = 0;
  int length = 0;
  bool success = false;
  bool terminated = false;
  bool truncated = false;
};

// Receives every step of an episode (obs before the action, the action taken, the result, the
// obs after), e.g. to publish transitions; may be empty.
using StepObserver = std::function<void(const float* obs, const float* action,
                                        const StepResult& result, const float* next_obs)>;

// Runs one episode from env.Reset(seed). Policy noise comes from `rng`. When `trajectory` is
// given, the episode is appended to it in OGBench's layout: one row per step (obs before the
// action, action, qpos, qvel, reward, mask), then a row with the final observation marked
// terminal (so a loader reads exactly the episode's transitions back).
EpisodeResult RunEpisode(Env& env, Policy& policy, std::uint64_t seed, Rng& rng, double noise,
                         const StepObserver& observer = {}, OgbenchEpisodes* trajectory = nullptr);

struct EvalSummary {
  int episodes = 0;
  double success = 0;      // success rate x 100 (OGBench's metric)
  double success_std = 0;  // std over episodes of success x 100
  double mean_return = 0;
  double return_std = 0;
  double mean_length = 0;
  std::vector<EpisodeResult> results;
};

// `episodes` evaluation episodes (no exploration noise), episode e from seed + e. `observer`
// sees every step (an actor keeps its status alive through a long evaluation with it).
EvalSummary Evaluate(Env& env, Policy& policy, int episodes, std::uint64_t seed,
                     OgbenchEpisodes* trajectories = nullptr,
                     const std::function<void(int, int)>& progress = {},
                     const StepObserver& observer = {});

// Mean and std of a summary's results (for combining summaries from several threads).
void Summarise(EvalSummary& summary);

}  // namespace dfc::actor
