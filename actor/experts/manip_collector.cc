#include "actor/experts/manip_collector.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "actor/envs/registry.h"
#include "actor/experts/episode_collection.h"
#include "actor/experts/manip_markov_oracle.h"
#include "actor/experts/manip_plan_oracle.h"
#include "common/rng.h"

namespace dfc::actor {
namespace {

constexpr std::uint64_t kSeedSalt = 0xC0BEC0DEull;
constexpr double kNoiseStd[5] = {1, 1, 1, 3, 10};  // times xi

// The play or the noisy oracle, behind one interface.
class Oracle {
 public:
  Oracle(ManipDataKind kind, const tasks::ManipLayout& layout, const ManipCollectOptions& o)
      : kind_(kind),
        plan_([&] {
          ManipPlanOptions p = DefaultPlanOptions(layout.family);
          p.noise = o.plan_noise;
          p.noise_smoothing = o.noise_smoothing;
          return p;
        }()),
        markov_(DefaultMarkovOptions(layout.family)) {}

  void Reset(const ManipInfo& info, Rng& rng) {
    if (kind_ == ManipDataKind::kPlay) {
      plan_.Reset(info, rng);
    } else {
      markov_.Reset(info, rng);
    }
  }
  void SelectAction(const ManipInfo& info, double a[5]) {
    if (kind_ == ManipDataKind::kPlay) {
      plan_.SelectAction(info, a);
    } else {
      markov_.SelectAction(info, a);
    }
  }
  bool done() const { return kind_ == ManipDataKind::kPlay ? plan_.done() : markov_.done(); }

 private:
  ManipDataKind kind_;
  ManipPlanOracle plan_;
  ManipMarkovOracle markov_;
};

struct EpisodeOut {
  EpisodeRows rows;
  std::vector<std::int64_t> buttons;
  int retries = 0;
  std::int64_t subtasks = 0;
};

struct Worker {
  std::unique_ptr<ManipEnv> env;
  std::unique_ptr<Oracle> oracle;
};

// One episode (with scene's retries) into `out`.
void CollectEpisode(Worker& w, const tasks::ManipLayout& layout, const ManipCollectOptions& o,
                    double p_random, int episode, EpisodeOut& out) {
  ManipEnv& env = *w.env;
  Oracle& oracle = *w.oracle;
  const int obs_dim = layout.obs_dim, nq = layout.qpos_dim, nv = layout.qvel_dim;
  const int nb = layout.family == tasks::ManipFamily::kCube ? 0 : layout.buttons;
  const std::size_t steps = static_cast<std::size_t>(o.episode_steps);
  float obs[128], next_obs[128], qpos[kMaxManipQpos], qvel[kMaxManipQpos];
  std::int64_t buttons[kMaxButtons];
  Rng rng(EpisodeSeed(o.seed, episode, kSeedSalt));
  for (;;) {
    // A retried episode starts over (the buffers keep their capacity).
    out.rows.obs.clear();
    out.rows.actions.clear();
    out.rows.qpos.clear();
    out.rows.qvel.clear();
    out.rows.terminals.clear();
    out.buttons.clear();
    out.rows.obs.reserve(steps * obs_dim);
    out.rows.actions.reserve(steps * 5);
    out.rows.qpos.reserve(steps * nq);
    out.rows.qvel.reserve(steps * nv);
    out.rows.terminals.reserve(steps);
    out.buttons.reserve(steps * nb);
    env.ResetForCollection(rng.Next(), obs);
    const double p_stack = SampleStackProbability(layout, rng);
    const double xi = o.kind == ManipDataKind::kNoisy ? rng.Uniform(0, o.max_xi) : 0.0;
    // The info the next action is chosen from: the last step's (see the header on the quirk).
    ManipInfo info = env.info();
    oracle.Reset(info, rng);
    ++out.subtasks;
    bool healthy = true;
    for (std::size_t t = 0; t < steps; ++t) {
      double a[5], chosen[5] = {0, 0, 0, 0, 0};
      const bool random = p_random > 0 && rng.UniformDouble() < p_random;
      if (random) {
        for (double& v : a) v = rng.Uniform(-1, 1);
      } else {
        oracle.SelectAction(info, a);
        std::memcpy(chosen, a, sizeof(a));
        if (o.kind == ManipDataKind::kNoisy) {
          for (int k = 0; k < 5; ++k) a[k] += rng.Normal() * xi * kNoiseStd[k];
        }
      }
      float action[5];
      for (int k = 0; k < 5; ++k) action[k] = static_cast<float>(std::clamp(a[k], -1.0, 1.0));
      env.Step(action, next_obs);
      const ManipInfo step_info = env.info();
      const bool switched = oracle.done();
      if (switched) {
        env.SetNewTarget(p_stack);
        oracle.Reset(env.info(), rng);
        ++out.subtasks;
      }
      if (o.trace) {
        ManipTraceStep s;
        s.episode = episode;
        s.step = static_cast<int>(t);
        s.info = &info;
        s.random_action = random;
        s.oracle_action = random ? nullptr : chosen;
        s.switched = switched;
        s.next_target = switched ? &env.info() : nullptr;
        o.trace(s);
      }
      // The next action is chosen from this step's info, taken before SetNewTarget (OGBench's
      // loop keeps it), so after a switch its target fields are the finished subtask's.
      info = step_info;
      env.GetPrevQpos(qpos);
      env.GetPrevQvel(qvel);
      out.rows.obs.insert(out.rows.obs.end(), obs, obs + obs_dim);
      out.rows.actions.insert(out.rows.actions.end(), action, action + 5);
      out.rows.qpos.insert(out.rows.qpos.end(), qpos, qpos + nq);
      out.rows.qvel.insert(out.rows.qvel.end(), qvel, qvel + nv);
      out.rows.terminals.push_back(t + 1 == steps ? 1 : 0);
      if (nb > 0) {
        env.GetPrevButtonStates(buttons);
        out.buttons.insert(out.buttons.end(), buttons, buttons + nb);
      }
      if (layout.family == tasks::ManipFamily::kScene && !SceneCubeHealthy(qpos)) healthy = false;
      std::memcpy(obs, next_obs, sizeof(float) * obs_dim);
    }
    if (healthy) return;
    ++out.retries;  // OGBench drops the episode and collects another
  }
}

}  // namespace

int OgbenchManipEpisodes(const tasks::ManipLayout& layout) {
  if (layout.scene == "cube-triple") return 3000;
  if (layout.scene == "cube-quadruple") return 5000;
  return 1000;
}

double DefaultRandomActionProbability(ManipDataKind kind, tasks::ManipFamily family) {
  if (kind == ManipDataKind::kPlay) return 0;
  return family == tasks::ManipFamily::kPuzzle ? 0.2 : 0.1;
}

double SampleStackProbability(const tasks::ManipLayout& layout, Rng& rng) {
  if (layout.family != tasks::ManipFamily::kCube) return 0.5;
  switch (layout.cubes) {
    case 1:
      return 0;
    case 2:
      return rng.Uniform(0, 0.25);
    case 3:
      return rng.Uniform(0.05, 0.35);
    default:
      return rng.Uniform(0.1, 0.5);
  }
}

bool SceneCubeHealthy(const float* qpos) {
  const float y = qpos[15], z = qpos[16];                    // the scene's one cube: qpos 14..16
  if (y >= 0.29f) return false;                              // too far right
  if (y <= -0.3f && (z < 0.06f || z > 0.08f)) return false;  // too far left, not in the drawer
  return true;
}

StatusOr<ManipEnvFactory> ManipCollectionEnvFactory(const tasks::ManipLayout& layout,
                                                    int episode_steps) {
  ManipEnvOptions options;
  options.terminate_at_goal = false;  // OGBench's terminate_at_goal=False: episodes only truncate
  options.max_episode_steps = episode_steps;
  const std::string name = layout.scene + "-play-v0";
  // One env first, so that a scene dfc cannot build fails here, with the registry's message.
  DFC_RETURN_IF_ERROR_CTX(MakeManipEnvFor(name, layout, layout.default_task, options).status(),
                          "collecting " + layout.scene + " data");
  const tasks::ManipLayout* l = &layout;
  return ManipEnvFactory(
      [l, name, options]() { return MakeManipEnvFor(name, *l, l->default_task, options); });
}

StatusOr<ManipData> CollectManipData(const tasks::ManipLayout& layout,
                                     const ManipEnvFactory& make_env,
                                     const ManipCollectOptions& options) {
  ManipCollectOptions o = options;
  if (o.episodes <= 0) o.episodes = OgbenchManipEpisodes(layout);
  if (o.episode_steps < 2) {
    return Status::Error("episode_steps must be at least 2 (got " +
                         std::to_string(o.episode_steps) + ")");
  }
  const double p_random =
      o.p_random >= 0 ? o.p_random : DefaultRandomActionProbability(o.kind, layout.family);
  std::vector<EpisodeOut> episodes(static_cast<std::size_t>(o.episodes));
  DFC_RETURN_IF_ERROR(ParallelEpisodes(
      o.episodes, o.threads, o.progress,
      [&]() -> StatusOr<Worker> {
        Worker w;
        DFC_ASSIGN_OR_RETURN(w.env, make_env());
        w.oracle = std::make_unique<Oracle>(o.kind, layout, o);
        return w;
      },
      [&](Worker& w, int e) {
        CollectEpisode(w, layout, o, p_random, o.first_episode + e, episodes[e]);
      }));

  ManipData data;
  OgbenchEpisodes& raw = data.raw;
  raw.obs_dim = layout.obs_dim;
  raw.action_dim = 5;
  raw.qpos_dim = layout.qpos_dim;
  raw.qvel_dim = layout.qvel_dim;
  data.buttons = layout.family == tasks::ManipFamily::kCube ? 0 : layout.buttons;
  const std::size_t rows = static_cast<std::size_t>(o.episodes) * o.episode_steps;
  raw.observations.reserve(rows * raw.obs_dim);
  raw.actions.reserve(rows * 5);
  raw.qpos.reserve(rows * raw.qpos_dim);
  raw.qvel.reserve(rows * raw.qvel_dim);
  raw.terminals.reserve(rows);
  data.button_states.reserve(rows * data.buttons);
  std::vector<EpisodeRows> rows_only;
  for (EpisodeOut& e : episodes) {
    data.retried_episodes += e.retries;
    data.subtasks += e.subtasks;
    data.button_states.insert(data.button_states.end(), e.buttons.begin(), e.buttons.end());
    e.buttons = {};
    rows_only.push_back(std::move(e.rows));
  }
  AppendEpisodes(rows_only, raw);
  return data;
}

}  // namespace dfc::actor
