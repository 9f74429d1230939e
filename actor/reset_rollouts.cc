#include "actor/reset_rollouts.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "common/rng.h"

namespace dfc::actor {

StatusOr<MonteCarloReturns> RolloutReturnsFromReset(const EnvFactory& make_env,
                                                    const PolicyFactory& make_policy,
                                                    const ResetRolloutOptions& o) {
  const int n = std::max(0, o.rollouts);
  const int threads = std::clamp(o.threads, 1, std::max(1, n));
  // One env, one policy and one set of buffers per thread, built here: nothing is allocated
  // inside a rollout, and the factories need not be thread-safe.
  struct Worker {
    std::unique_ptr<Env> env;
    std::unique_ptr<Policy> policy;
    std::vector<float> obs, next, action;
  };
  std::vector<Worker> workers(threads);
  for (Worker& w : workers) {
    DFC_ASSIGN_OR_RETURN(w.env, make_env());
    DFC_ASSIGN_OR_RETURN(w.policy, make_policy());
    const EnvSpec& spec = w.env->spec();
    if (static_cast<int>(o.first_action.size()) != spec.action_dim ||
        w.policy->obs_dim() != spec.obs_dim || w.policy->action_dim() != spec.action_dim) {
      return Status::Error(
          "rollouts in " + spec.name + ": the env takes observations of " +
          std::to_string(spec.obs_dim) + " values and actions of " +
          std::to_string(spec.action_dim) + ", the policy " + std::to_string(w.policy->obs_dim()) +
          " and " + std::to_string(w.policy->action_dim()) + ", the first action has " +
          std::to_string(o.first_action.size()) + "; use a checkpoint trained on this env");
    }
    w.obs.resize(spec.obs_dim);
    w.next.resize(spec.obs_dim);
    w.action.resize(spec.action_dim);
  }
  std::vector<double> returns(n);
  std::vector<int> cut(n);
#pragma omp parallel num_threads(threads)
  {
    Worker& w = workers[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      w.env->Reset(o.start_seed, w.obs.data());
      Rng rng(o.seed + static_cast<std::uint64_t>(k));
      const OneReturn one =
          RolloutOnce(*w.env, *w.policy, o.first_action, o.gamma, rng, w.obs, w.next, w.action);
      returns[k] = one.g;
      cut[k] = one.truncated;
    }
  }
  MonteCarloReturns out;
  out.returns = std::move(returns);
  std::sort(out.returns.begin(), out.returns.end());
  for (int c : cut) out.truncated += c;
  double sum = 0, sq = 0;
  for (double g : out.returns) sum += g;
  out.mean = n > 0 ? sum / n : 0;
  for (double g : out.returns) sq += (g - out.mean) * (g - out.mean);
  out.std = n > 0 ? std::sqrt(sq / n) : 0;
  return out;
}

}  // namespace dfc::actor
