// The true return distribution of a policy from a state-action, by Monte Carlo rollouts in the
// simulated env, and the distances a user reads a critic's distribution against it.
//
// A critic's Z(s, a) is the law of sum_t gamma^t r_t when the episode starts at s, takes a first
// and then follows the policy, with no bootstrap past a success (the mask is 0 there). The
// rollouts below measure exactly that, up to the env's time limit: an episode cut by the limit
// counts its partial sum, and `truncated` says how many were (a critic bootstraps past the limit,
// so a high count means the comparison is not like for like).
//
// Thread-safety: reentrant; the env, policy and rng belong to the caller.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "actor/envs/env.h"
#include "actor/envs/point_maze_env.h"
#include "actor/policy.h"
#include "common/rng.h"

namespace dfc::actor {

struct MonteCarloReturns {
  std::vector<double> returns;  // sorted ascending, one per rollout
  int truncated = 0;            // rollouts cut by the time limit before success
  double mean = 0;
  double std = 0;
};

// One return from the env's current state (just reset, `obs` its observation): `first_action`,
// then the policy with its noise from `rng`, to a success or the episode's end, discounted by
// `gamma`. obs, next and action are the caller's buffers (obs_dim, obs_dim, action_dim values),
// so a rollout allocates nothing.
struct OneReturn {
  double g = 0;
  bool truncated = false;  // cut by the time limit (or a refused step) before success
};
OneReturn RolloutOnce(Env& env, Policy& policy, const std::vector<float>& first_action,
                      double gamma, Rng& rng, std::vector<float>& obs, std::vector<float>& next,
                      std::vector<float>& action);

// `rollouts` episodes, rollout k from env.Reset(seed + k) moved to `xy` (no start noise), first
// action `first_action`, then the policy (its noise from an Rng seeded with seed + k), no
// exploration noise. Discounted by `gamma`.
MonteCarloReturns RolloutReturns(PointMazeEnv& env, Policy& policy, std::array<double, 2> xy,
                                 const std::vector<float>& first_action, double gamma, int rollouts,
                                 std::uint64_t seed);

// The quantile midpoints tau_i = (2i - 1) / 2M, i = 1..M, of an M-atom critic.
std::vector<double> QuantileMidpoints(int m);

// The tau-quantile of sorted samples (the lower empirical quantile, F^-1(tau)).
double EmpiricalQuantile(const std::vector<double>& sorted, double tau);

// The Huber quantile at tau: the minimiser over q of the mean of |tau - 1{z < q}| H_kappa(z - q)
// over the samples, the fixed point of the quantile Huber loss (learner/agents/losses.h) that the
// main critic is distilled with. kappa -> 0 gives the quantile; a large kappa pulls it toward the
// expectile. Found by bisection on the derivative, which is monotone in q.
double HuberQuantile(const std::vector<double>& sorted, double tau, double kappa);

// The 1-Wasserstein distance between two equally weighted sample sets (any sizes), i.e. the
// integral over u of |F_a^-1(u) - F_b^-1(u)|, exact for step quantile functions. Both sorted.
double Wasserstein1(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace dfc::actor
