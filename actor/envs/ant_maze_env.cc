#include "actor/envs/ant_maze_env.h"

#include <algorithm>
#include <cmath>

#include "actor/envs/ant_mjcf.h"
#include "actor/envs/ant_physics.h"
#include "common/check.h"
#include "common/tasks/task_registry.h"
#include "common/tasks/task_table.h"

namespace dfc::actor {
namespace {

constexpr double kOgbenchStartNoise = 1.0;

}  // namespace

StatusOr<AntMazeSpec> FindAntMazeSpec(const std::string& env_name) {
  DFC_ASSIGN_OR_RETURN(const tasks::TaskInfo info,
                       tasks::FindTaskFor(env_name, tasks::Capability::kSimulate));
  if (info.body != tasks::Body::kAnt || info.maze.empty()) {
    return Status::Error(env_name + " is not an ant maze; the tasks dfc simulates:" +
                         tasks::TaskList(tasks::Capability::kSimulate));
  }
  AntMazeSpec spec;
  spec.env_name = env_name;
  spec.map = tasks::FindMazeMap(info.maze);
  spec.max_episode_steps = info.max_episode_steps;
  if (info.family == tasks::Family::kD4rlAntmaze) {
    // D4RL's evaluation maps (docs/tasks.md, "The ant"): start S (1,1); goal G umaze (3,1),
    // medium (6,6), large (7,9); play and diverse differ only in their data.
    spec.family = AntFamily::kD4rl;
    spec.start = {1, 1};
    spec.goal = info.maze == "umaze" ? Cell{3, 1} : info.maze == "medium" ? Cell{6, 6} : Cell{7, 9};
  } else {
    spec.family = AntFamily::kOgbench;
    spec.start = spec.map->tasks[info.task - 1].init;
    spec.goal = spec.map->tasks[info.task - 1].goal;
  }
  return spec;
}

AntMazeEnv::AntMazeEnv(AntMazeSpec spec, SharedModel model, AntEnvOptions options)
    : spec_(std::move(spec)),
      grid_(*spec_.map),
      options_(options),
      model_(std::move(model)),
      data_(MakeData(model_.get())) {
  DFC_CHECK(model_->nq == kAntQpos && model_->nv == kAntQvel && model_->nu == kAntActions)
      << "AntMazeEnv needs the ant model";
  env_spec_.name = spec_.env_name;
  env_spec_.obs_dim = kAntQpos + kAntQvel;
  env_spec_.action_dim = kAntActions;
  env_spec_.qpos_dim = kAntQpos;
  env_spec_.qvel_dim = kAntQvel;
  env_spec_.max_episode_steps =
      options_.max_episode_steps > 0 ? options_.max_episode_steps : spec_.max_episode_steps;
  goal_xy_ = grid_.Center(spec_.goal);
}

void AntMazeEnv::Reset(std::uint64_t seed, float* obs) { ResetAt(seed, spec_.start, obs); }

void AntMazeEnv::ResetAt(std::uint64_t seed, Cell start_cell, float* obs) {
  rng_ = Rng(seed);
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  AntPhysics::ResetWithNoise(m, d, rng_);
  const auto start = grid_.Center(start_cell);
  if (spec_.family == AntFamily::kD4rl) {
    // The start cell (1,1) is the origin, where the model's torso stands.
    d->qpos[0] += start[0];
    d->qpos[1] += start[1];
    const auto g = grid_.Center(spec_.goal);
    goal_xy_ = {g[0] + rng_.Uniform(0, 1) + rng_.Uniform(0, 0.5),
                g[1] + rng_.Uniform(0, 1) + rng_.Uniform(0, 0.5)};
  } else {
    // OGBench's maze reset steps the ant 5 times with random actions only to photograph the goal
    // observation, then resets the ant afresh (the same noise) and moves it to the init cell:
    // the episode starts from that second reset (ogbench/locomaze/maze.py, reset).
    d->qpos[0] = start[0] + rng_.Uniform(-kOgbenchStartNoise, kOgbenchStartNoise);
    d->qpos[1] = start[1] + rng_.Uniform(-kOgbenchStartNoise, kOgbenchStartNoise);
    goal_xy_ = grid_.Center(spec_.goal);
  }
  mj_forward(m, d);
  steps_ = 0;
  done_ = false;
  WriteObs(obs);
}

void AntMazeEnv::ResetAtXy(std::uint64_t seed, std::array<double, 2> xy, float* obs) {
  ResetAt(seed, spec_.start, obs);  // the noise, the goal, the counters
  mjData* d = data_.get();
  d->qpos[0] = xy[0];
  d->qpos[1] = xy[1];
  mj_forward(model_.get(), d);
  WriteObs(obs);
}

bool AntMazeEnv::AtGoal() const {
  return std::hypot(data_->qpos[0] - goal_xy_[0], data_->qpos[1] - goal_xy_[1]) <=
         spec_.success_threshold;
}

StepResult AntMazeEnv::Step(const float* action, float* obs) {
  DFC_CHECK(!done_) << "Step after the end of an episode: call Reset first";
  StepResult result;
  const bool success_before = AtGoal();
  const bool refused = !physics_.Act(model_.get(), data_.get(), action);
  ++steps_;
  if (refused) {
    ++warnings_;
    result.truncated = true;
  } else if (spec_.family == AntFamily::kD4rl) {
    result.success = AtGoal();  // judged after the step
    result.reward = result.success ? 1.0f : 0.0f;
  } else {
    result.success = success_before;  // OGBench 'pre'
    result.reward = result.success ? 0.0f : -1.0f;
  }
  result.terminated = result.success && options_.terminate_at_goal;
  if (!result.terminated && steps_ >= env_spec_.max_episode_steps) result.truncated = true;
  done_ = result.terminated || result.truncated;
  WriteObs(obs);
  return result;
}

void AntMazeEnv::WriteObs(float* obs) const {
  for (int i = 0; i < kAntQpos; ++i) obs[i] = static_cast<float>(data_->qpos[i]);
  for (int i = 0; i < kAntQvel; ++i) obs[kAntQpos + i] = static_cast<float>(data_->qvel[i]);
}

void AntMazeEnv::GetQpos(float* qpos) const {
  for (int i = 0; i < kAntQpos; ++i) qpos[i] = static_cast<float>(data_->qpos[i]);
}

void AntMazeEnv::GetQvel(float* qvel) const {
  for (int i = 0; i < kAntQvel; ++i) qvel[i] = static_cast<float>(data_->qvel[i]);
}

}  // namespace dfc::actor
