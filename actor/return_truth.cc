#include "actor/return_truth.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"
#include "common/rng.h"

namespace dfc::actor {

OneReturn RolloutOnce(Env& env, Policy& policy, const std::vector<float>& first_action,
                      double gamma, Rng& rng, std::vector<float>& obs, std::vector<float>& next,
                      std::vector<float>& action) {
  action = first_action;
  OneReturn out;
  double discount = 1;
  for (;;) {
    const StepResult r = env.Step(action.data(), next.data());
    out.g += discount * r.reward;
    discount *= gamma;
    // A success ends the return (mask 0 there), whether or not the env ends the episode.
    if (r.success || r.terminated || r.truncated) {
      out.truncated = r.truncated && !r.success;
      return out;
    }
    obs.swap(next);
    policy.Act(obs.data(), action.data(), rng);
  }
}

MonteCarloReturns RolloutReturns(PointMazeEnv& env, Policy& policy, std::array<double, 2> xy,
                                 const std::vector<float>& first_action, double gamma, int rollouts,
                                 std::uint64_t seed) {
  const int obs_dim = env.spec().obs_dim;
  const int action_dim = env.spec().action_dim;
  DFC_CHECK(static_cast<int>(first_action.size()) == action_dim)
      << "first action has " << first_action.size() << " values, the env takes " << action_dim;
  std::vector<float> obs(obs_dim), next(obs_dim), action(first_action);
  MonteCarloReturns out;
  out.returns.reserve(rollouts);
  for (int k = 0; k < rollouts; ++k) {
    env.Reset(seed + k, obs.data());
    env.SetXy(xy[0], xy[1]);
    env.GetQpos(obs.data());  // point-maze observations are the position
    Rng rng(seed + k);
    const OneReturn one = RolloutOnce(env, policy, first_action, gamma, rng, obs, next, action);
    out.truncated += one.truncated;
    out.returns.push_back(one.g);
  }
  std::sort(out.returns.begin(), out.returns.end());
  double sum = 0, sq = 0;
  for (double g : out.returns) sum += g;
  out.mean = rollouts > 0 ? sum / rollouts : 0;
  for (double g : out.returns) sq += (g - out.mean) * (g - out.mean);
  out.std = rollouts > 0 ? std::sqrt(sq / rollouts) : 0;
  return out;
}

std::vector<double> QuantileMidpoints(int m) {
  std::vector<double> taus(m);
  for (int i = 0; i < m; ++i) taus[i] = (2.0 * i + 1.0) / (2.0 * m);
  return taus;
}

double EmpiricalQuantile(const std::vector<double>& sorted, double tau) {
  DFC_CHECK(!sorted.empty()) << "quantile of no samples";
  const auto n = static_cast<double>(sorted.size());
  const auto i = static_cast<std::size_t>(std::clamp(std::ceil(tau * n) - 1, 0.0, n - 1));
  return sorted[i];
}

double HuberQuantile(const std::vector<double>& sorted, double tau, double kappa) {
  DFC_CHECK(!sorted.empty()) << "Huber quantile of no samples";
  DFC_CHECK(kappa > 0) << "kappa must be positive";
  // -d/dq of the mean loss, times kappa: decreasing in q, positive below the minimiser.
  auto slope = [&](double q) {
    double d = 0;
    for (double z : sorted) {
      const double u = z - q;
      d += u >= 0 ? tau * std::min(u, kappa) : -(1 - tau) * std::min(-u, kappa);
    }
    return d;
  };
  double lo = sorted.front(), hi = sorted.back();
  for (int it = 0; it < 100 && hi - lo > 1e-12 * (1 + std::abs(lo) + std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    (slope(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double Wasserstein1(const std::vector<double>& a, const std::vector<double>& b) {
  DFC_CHECK(!a.empty() && !b.empty()) << "W1 of an empty sample set";
  // Walk the merged breakpoints k/|a| and l/|b| of the two step quantile functions.
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double u = 0, w1 = 0;
  while (i < a.size() && j < b.size()) {
    const double next = std::min((i + 1) / na, (j + 1) / nb);
    w1 += (next - u) * std::abs(a[i] - b[j]);
    u = next;
    if ((i + 1) / na <= next) ++i;
    if ((j + 1) / nb <= next) ++j;
  }
  return w1;
}

}  // namespace dfc::actor
