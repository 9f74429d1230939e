// PointMazeEnv: OGBench's point maze (docs/tasks.md, "OGBench's point maze semantics") on our
// generated MJCF, plus the mechanics of our showcase mazes (maze_specs.h).
//
// Semantics (OGBench singletask, success_timing 'pre'):
//   obs = the point's xy. Reset puts it at the start cell's centre + U(-1, 1) per coordinate.
//   Step(a): success = |xy - goal| <= 1.0 judged on the state *before* the step; reward =
//   success - 1 (minus a risky-zone penalty, drawn on the state before the step); then the point
//   moves: a is clipped to [-1, 1] and the point is driven at the velocity that carries it by
//   exactly 0.2 a over the 5 physics substeps in free space (OGBench's qpos += 0.2 a), walls
//   stopping it; the velocity is zeroed afterwards (kinematic). A teleporter the point ends up
//   within 1.5 of sends it to a random exit. terminated = success (unless the collector turned
//   terminate_at_goal off); truncated at max_episode_steps, or when MuJoCo refuses the state
//   (bad qpos / qvel / qacc, e.g. a non-finite action): the state is put back as before the
//   step and the refusal counted.
//
// Owns one mjData (the model is shared) and its Rng (start noise, teleporter exits, penalties).
// Thread-safety: none; one instance per thread.
#pragma once

#include <array>
#include <cstdint>

#include "actor/envs/env.h"
#include "actor/envs/maze_grid.h"
#include "actor/envs/maze_specs.h"
#include "actor/envs/mujoco_model.h"
#include "common/rng.h"

namespace dfc::actor {

struct MazeEnvOptions {
  bool terminate_at_goal = true;  // data collectors turn it off and move the goal themselves
  int max_episode_steps = 0;      // 0: the task's (1000 for OGBench's mazes)
};

class PointMazeEnv final : public Env {
 public:
  PointMazeEnv(MazeSpec spec, SharedModel model, MazeEnvOptions options = {});

  const EnvSpec& spec() const override { return env_spec_; }
  void Reset(std::uint64_t seed, float* obs) override;
  StepResult Step(const float* action, float* obs) override;
  void GetQpos(float* qpos) const override;
  void GetQvel(float* qvel) const override;
  std::int64_t simulator_warnings() const override { return warnings_; }
  int episode_step() const override { return steps_; }

  // For collectors and tests.
  // Reset at `start` (+ the start noise) instead of the task's start cell.
  void ResetAt(std::uint64_t seed, Cell start, float* obs);
  void set_goal(Cell goal);
  std::array<double, 2> goal_xy() const { return goal_xy_; }
  std::array<double, 2> xy() const;
  // Moves the point (no step counted); for geometry tests.
  void SetXy(double x, double y);
  const MazeSpec& maze() const { return spec_; }
  const MazeGrid& grid() const { return grid_; }
  bool AtGoal() const;
  std::int64_t teleports() const { return teleports_; }
  std::int64_t penalties() const { return penalties_; }

 private:
  void WriteObs(float* obs) const;
  bool InRiskyCell(double x, double y) const;

  MazeSpec spec_;
  MazeGrid grid_;
  MazeEnvOptions options_;
  EnvSpec env_spec_;
  SharedModel model_;
  DataPtr data_;
  Rng rng_{0};
  std::array<double, 2> goal_xy_{};
  int steps_ = 0;
  bool done_ = true;
  std::int64_t warnings_ = 0;
  std::int64_t teleports_ = 0;
  std::int64_t penalties_ = 0;
};

}  // namespace dfc::actor
