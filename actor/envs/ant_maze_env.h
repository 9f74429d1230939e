// AntMazeEnv: the ant (ant_mjcf.h) in a maze, with the semantics of the dataset family the task
// name comes from (docs/tasks.md, "The ant"), so a policy trained on D4RL's or OGBench's files is
// evaluated the way their authors evaluated it.
//
// Both families: obs = qpos[0:15] ++ qvel[0:14] (29 floats: torso xyz, quaternion w x y z, the 8
// joint angles hip_1, ankle_1, ..., ankle_4, then the 14 velocities); an action a in [-1, 1]^8
// (clipped) drives the motors at torque 30 a for 5 steps of 0.02 s (10 Hz); no termination when
// the ant falls or flips; success = the torso's xy within 0.5 of the goal.
//   D4RL antmaze v2 (antmaze-umaze-v2, ...-medium-play-v2, ...): reset at MuJoCo's qpos0 (torso
//     at the start cell (1,1) = xy (0, 0), z 0.75, upright, joints 0) plus U(-0.1, 0.1) on every
//     qpos coordinate and N(0, 0.1^2) on every qvel; the goal is the G cell's centre plus
//     U(0, 1) + U(0, 0.5) per coordinate, drawn anew at every reset; reward 1 and terminated
//     when the state *after* the step succeeds; 700 steps (umaze) or 1000.
//   OGBench antmaze singletask (antmaze-large-navigate-singletask-task1-v0, ...): reset with the
//     same noise, then the torso's xy put at the task's init cell centre plus U(-1, 1) per
//     coordinate (OGBench's 5 random-action steps only make its goal observation, from a reset
//     the episode does not start from); the goal is the goal cell's centre; reward
//     success - 1 and terminated = success judged on the state *before* the step ('pre', as the
//     datasets are labelled); 1000 steps.
// A non-finite action or a state MuJoCo refuses (bad qpos / qvel / qacc) ends the episode as
// truncated with the state put back as before the step, and is counted.
//
// Owns one mjData (the model is shared) and its Rng. Reset and Step allocate nothing.
// Thread-safety: none; one instance per thread.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "actor/envs/ant_physics.h"
#include "actor/envs/env.h"
#include "actor/envs/maze_grid.h"
#include "actor/envs/mujoco_model.h"
#include "common/rng.h"
#include "common/status.h"

namespace dfc::actor {

enum class AntFamily { kD4rl, kOgbench };

struct AntMazeSpec {
  std::string env_name;
  const tasks::MazeMap* map = nullptr;
  AntFamily family = AntFamily::kOgbench;
  Cell start;
  Cell goal;
  int max_episode_steps = 1000;
  double success_threshold = 0.5;
};

// The ant maze called `env_name` (the registry's antmaze-* names that dfc simulates), or the
// registry's error listing the tasks dfc simulates.
StatusOr<AntMazeSpec> FindAntMazeSpec(const std::string& env_name);

struct AntEnvOptions {
  bool terminate_at_goal = true;  // data collectors turn it off and move the goal themselves
  int max_episode_steps = 0;      // 0: the task's
};

class AntMazeEnv final : public Env {
 public:
  AntMazeEnv(AntMazeSpec spec, SharedModel model, AntEnvOptions options = {});

  const EnvSpec& spec() const override { return env_spec_; }
  void Reset(std::uint64_t seed, float* obs) override;
  // Reset with the episode starting in `start` instead of the task's start cell (collectors).
  void ResetAt(std::uint64_t seed, Cell start, float* obs);
  // Reset with the torso's xy set to `xy`, replacing the reset noise's xy rather than adding to
  // it (D4RL's multistart reset, non_zero_reset; collectors).
  void ResetAtXy(std::uint64_t seed, std::array<double, 2> xy, float* obs);
  StepResult Step(const float* action, float* obs) override;
  void GetQpos(float* qpos) const override;
  void GetQvel(float* qvel) const override;
  std::int64_t simulator_warnings() const override { return warnings_; }
  int episode_step() const override { return steps_; }

  // For collectors and tests.
  const AntMazeSpec& ant_maze() const { return spec_; }
  const MazeGrid& grid() const { return grid_; }
  std::array<double, 2> goal_xy() const { return goal_xy_; }
  void set_goal_xy(double x, double y) { goal_xy_ = {x, y}; }
  std::array<double, 2> xy() const { return {data_->qpos[0], data_->qpos[1]}; }
  bool AtGoal() const;
  const mjModel* model() const { return model_.get(); }
  // The simulation state, for tests that place the ant (mj_forward after a change).
  mjData* data() { return data_.get(); }

 private:
  void WriteObs(float* obs) const;

  AntMazeSpec spec_;
  MazeGrid grid_;
  AntEnvOptions options_;
  EnvSpec env_spec_;
  SharedModel model_;
  DataPtr data_;
  Rng rng_{0};
  std::array<double, 2> goal_xy_{};
  AntPhysics physics_;
  int steps_ = 0;
  bool done_ = true;
  std::int64_t warnings_ = 0;
};

}  // namespace dfc::actor
