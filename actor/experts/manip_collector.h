// Manipulation data collection as OGBench's generate_manipspace.py does it (docs/tasks.md, "Data:
// play and noisy"), for cube, scene and puzzle:
//   - the env in data-collection mode (ManipEnv::ResetForCollection), 1001 steps per episode,
//     never terminated early; episodes: 1000 (cube-triple 3000, cube-quadruple 5000), and the
//     `-val` file another tenth, collected as episodes N .. N + N / 10 - 1 of the same seed;
//   - per episode a stacking probability for later targets (single 0, double U(0, .25), triple
//     U(.05, .35), quadruple U(.1, .5), scene and puzzle .5);
//   - play: the plan oracle (manip_plan_oracle.h); noisy: the Markov oracle
//     (manip_markov_oracle.h) plus N(0, (xi, xi, xi, 3 xi, 10 xi)) with xi ~ U(0, 0.1) per
//     episode, and a uniform random action with probability 0.1 (puzzle 0.2); every action is
//     clipped to [-1, 1] before it is stepped and stored;
//   - when the oracle is done after a step: SetNewTarget(p_stack) and the oracle reset on the
//     new target. OGBench's quirk is kept: the next action is still chosen from the step's info
//     (taken before the switch), so its target fields are the previous subtask's; only the
//     Markov oracle reads them;
//   - scene's health check: an episode in which the cube reaches y >= 0.29, or y <= -0.3 outside
//     z in [0.06, 0.08] (not in the drawer), is dropped and collected again (its Rng continues);
//   - stored per step: the observation before the action, the clipped action, terminal = the
//     episode's last step, qpos / qvel before the action, and (scene, puzzle) the button states
//     before the action.
//
// Episode e draws everything from Rng(EpisodeSeed(seed, e, salt)): the env's reset seeds, the
// oracle's plans and noise, xi and p_stack, so a dataset is the same for any thread count.
// Thread-safety: CollectManipData is reentrant; progress is called from one thread at a time.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "actor/envs/manip_env.h"
#include "common/episodes.h"
#include "common/status.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

enum class ManipDataKind { kPlay, kNoisy };

// Makes one collection env (shared models, max_episode_steps = the episode length, no
// termination at the goal) per collector thread.
using ManipEnvFactory = std::function<StatusOr<std::unique_ptr<ManipEnv>>()>;

// The factory for `layout`'s scene; episode_steps is the truncation length.
StatusOr<ManipEnvFactory> ManipCollectionEnvFactory(const tasks::ManipLayout& layout,
                                                    int episode_steps);

// What one step of a collected episode saw, for tests (ManipCollectOptions::trace).
struct ManipTraceStep {
  int episode = 0;
  int step = 0;
  const ManipInfo* info = nullptr;  // what the oracle chose the action from
  bool random_action = false;
  const double* oracle_action = nullptr;  // the oracle's 5 values before noise (null if random)
  bool switched = false;  // the oracle was done after this step: a new target was drawn
  const ManipInfo* next_target = nullptr;  // when switched: the env's info after SetNewTarget
};

struct ManipCollectOptions {
  ManipDataKind kind = ManipDataKind::kPlay;
  int episodes = 0;          // 0: OGBench's (OgbenchManipEpisodes)
  int first_episode = 0;     // the index of the first episode (the -val split continues)
  int episode_steps = 1001;  // stored steps per episode
  double plan_noise = 0.1;   // play: the plan's noise level (OGBench's --noise)
  double noise_smoothing = 0.5;
  double max_xi = 0.1;   // noisy: xi ~ U(0, max_xi) per episode
  double p_random = -1;  // < 0: play 0, noisy 0.1 (puzzle 0.2)
  std::uint64_t seed = 0;
  int threads = 1;
  std::function<void(int, int)> progress;  // (episodes done, total)
  // Tests only: called after every step, from the collecting thread (use threads = 1).
  std::function<void(const ManipTraceStep&)> trace;
};

// OGBench's episodes per dataset (the train file; -val holds a tenth more).
int OgbenchManipEpisodes(const tasks::ManipLayout& layout);
// OGBench's random-action probability of the kind and family.
double DefaultRandomActionProbability(ManipDataKind kind, tasks::ManipFamily family);
// The episode's stacking probability (single 0, double U(0, .25), ...).
double SampleStackProbability(const tasks::ManipLayout& layout, Rng& rng);
// Scene's health check on one stored qpos row (OGBench's: the cube stays in view).
bool SceneCubeHealthy(const float* qpos);

struct ManipData {
  OgbenchEpisodes raw;                      // observations, actions, terminals, qpos, qvel
  int buttons = 0;                          // button states per row (scene 2, puzzle R x C)
  std::vector<std::int64_t> button_states;  // rows x buttons (empty for cube)
  int retried_episodes = 0;                 // scene health-check retries
  std::int64_t subtasks = 0;                // oracle subtasks started (all episodes)
};

StatusOr<ManipData> CollectManipData(const tasks::ManipLayout& layout,
                                     const ManipEnvFactory& make_env,
                                     const ManipCollectOptions& options);

}  // namespace dfc::actor
