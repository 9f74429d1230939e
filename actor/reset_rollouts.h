// Monte Carlo returns from a reset state: the truth `dfc inspect --start-seed` reads a critic
// against in any simulated env whose Reset is a pure function of the seed (the manipulation envs,
// the mazes, the ant), where a state cannot be written by hand as a point maze's position can
// (actor/return_truth.h's RolloutReturns does that).
//
// Rollout k: env.Reset(start_seed) (the same state every time), the first action, then the policy
// with its noise from an Rng seeded with seed + k, to a success or the episode's end, discounted
// by gamma (RolloutOnce). The env's dynamics are deterministic, so the spread of the returns is
// the stochastic policy's: the critics' Z(s, a) is the law of exactly that.
//
// Threads: OpenMP over k, one env and one policy per thread, each built by the caller's factory
// before the parallel region; every rollout is a function of (start_seed, first action, seed + k)
// alone, so the returns are the same for any thread count.
//
// Thread-safety: reentrant; the factories are called from the calling thread only.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "actor/envs/env.h"
#include "actor/policy.h"
#include "actor/return_truth.h"
#include "common/status.h"

namespace dfc::actor {

struct ResetRolloutOptions {
  std::uint64_t start_seed = 0;     // every rollout starts at env.Reset(start_seed)
  std::vector<float> first_action;  // action_dim values
  double gamma = 0.99;
  int rollouts = 0;
  std::uint64_t seed = 0;  // rollout k's policy noise: Rng(seed + k)
  int threads = 1;         // OpenMP threads (at most one per rollout)
};

using EnvFactory = std::function<StatusOr<std::unique_ptr<Env>>()>;
using PolicyFactory = std::function<StatusOr<std::unique_ptr<Policy>>()>;

// The returns, sorted, with their mean, std and how many the time limit cut. Refuses a first
// action or a policy whose dims differ from the env's.
StatusOr<MonteCarloReturns> RolloutReturnsFromReset(const EnvFactory& make_env,
                                                    const PolicyFactory& make_policy,
                                                    const ResetRolloutOptions& options);

}  // namespace dfc::actor
