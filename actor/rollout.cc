#include "actor/rollout.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/check.h"

namespace dfc::actor {
namespace {

// Every env's obs / action / qpos / qvel dims fit on the stack; the largest is puzzle-4x4's 83-D
// observation (docs/tasks.md, "The manipulation tasks").
constexpr int kMaxDim = 128;

void AppendRow(OgbenchEpisodes& t, const Env& env, const float* obs, const float* action,
               float reward, float mask, bool last) {
  float qpos[kMaxDim], qvel[kMaxDim];
  env.GetQpos(qpos);
  env.GetQvel(qvel);
  t.Append(obs, action, qpos, qvel, last);
  t.rewards.push_back(reward);
  t.masks.push_back(mask);
}

}  // namespace

EpisodeResult RunEpisode(Env& env, Policy& policy, std::uint64_t seed, Rng& rng, double noise,
                         const StepObserver& observer, OgbenchEpisodes* trajectory) {
  const EnvSpec& spec = env.spec();
  DFC_CHECK(spec.obs_dim <= kMaxDim && spec.action_dim <= kMaxDim && spec.qpos_dim <= kMaxDim &&
            spec.qvel_dim <= kMaxDim)
      << "RunEpisode: env " << spec.name << " has more than " << kMaxDim << " dims";
  float obs[kMaxDim], next[kMaxDim], action[kMaxDim];
  if (trajectory != nullptr && trajectory->rows() == 0) {
    trajectory->obs_dim = spec.obs_dim;
    trajectory->action_dim = spec.action_dim;
    trajectory->qpos_dim = spec.qpos_dim;
    trajectory->qvel_dim = spec.qvel_dim;
    trajectory->env = spec.name;
  }
  env.Reset(seed, obs);
  EpisodeResult result;
  for (;;) {
    policy.Act(obs, action, rng);
    if (noise > 0) {
      for (int d = 0; d < spec.action_dim; ++d) {
        action[d] = std::clamp(static_cast<float>(action[d] + noise * rng.Normal()), -1.0f, 1.0f);
      }
    }
    if (trajectory != nullptr) {
      // qpos / qvel before the action, as the datasets store them; reward and mask filled below.
      AppendRow(*trajectory, env, obs, action, 0, 0, false);
    }
    const StepResult r = env.Step(action, next);
    if (trajectory != nullptr) {
      trajectory->rewards.back() = r.reward;
      trajectory->masks.back() = r.terminated ? 0.0f : 1.0f;
    }
    if (observer) observer(obs, action, r, next);
    result.episode_return += r.reward;
    ++result.length;
    result.success = result.success || r.success;
    std::copy(next, next + spec.obs_dim, obs);
    if (r.terminated || r.truncated) {
      result.terminated = r.terminated;
      result.truncated = r.truncated;
      break;
    }
  }
  if (trajectory != nullptr) {
    std::fill(action, action + spec.action_dim, 0.0f);
    AppendRow(*trajectory, env, obs, action, 0, 0, true);
  }
  return result;
}

void Summarise(EvalSummary& s) {
  s.episodes = static_cast<int>(s.results.size());
  if (s.episodes == 0) return;
  double succ = 0, ret = 0, len = 0;
  for (const EpisodeResult& r : s.results) {
    succ += r.success ? 100.0 : 0.0;
    ret += r.episode_return;
    len += r.length;
  }
  s.success = succ / s.episodes;
  s.mean_return = ret / s.episodes;
  s.mean_length = len / s.episodes;
  double vs = 0, vr = 0;
  for (const EpisodeResult& r : s.results) {
    vs += std::pow((r.success ? 100.0 : 0.0) - s.success, 2);
    vr += std::pow(r.episode_return - s.mean_return, 2);
  }
  s.success_std = std::sqrt(vs / s.episodes);
  s.return_std = std::sqrt(vr / s.episodes);
}

EvalSummary Evaluate(Env& env, Policy& policy, int episodes, std::uint64_t seed,
                     OgbenchEpisodes* trajectories, const std::function<void(int, int)>& progress,
                     const StepObserver& observer) {
  EvalSummary summary;
  summary.results.reserve(static_cast<std::size_t>(episodes));
  Rng rng(seed ^ 0x5DEECE66Dull);
  for (int e = 0; e < episodes; ++e) {
    summary.results.push_back(RunEpisode(env, policy, seed + static_cast<std::uint64_t>(e), rng,
                                         0.0, observer, trajectories));
    if (progress) progress(e + 1, episodes);
  }
  Summarise(summary);
  return summary;
}

}  // namespace dfc::actor
