// AntXyEnv: `ant-xy-v0`, OGBench's online-ant-xy, the task its antmaze expert walker was trained
// on (docs/tasks.md, "ant-xy-v0: the walker's task"): the ant (ant_mjcf.h) on an open floor,
// rewarded for moving along a commanded direction.
//
// Semantics (OGBench's online-ant-v0 under its GymXYWrapper, resample interval 100):
//   obs = qpos[2:15] ++ qvel[0:14] ++ z: the ant without its xy (13 + 14) and the unit direction z
//   (2), 29 floats. Reset: qpos0 + U(-0.1, 0.1) on every qpos coordinate, qvel N(0, 0.1^2), z a
//   uniformly random unit vector. Step(a): torque 30 a for 5 steps of 0.02 s; reward = the
//   torso's xy displacement over the step, dotted with z; every 100 steps z is drawn anew (the
//   observation returned carries the new one). terminated when the ant is unhealthy: torso z
//   outside [0.2, 1.0] or a non-finite state (Gymnasium's Ant, terminate_when_unhealthy);
//   truncated at 1000 steps. success is never set: the task has no goal.
//
// Owns one mjData (the model is shared) and its Rng. Reset and Step allocate nothing.
// Thread-safety: none; one instance per thread.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "actor/envs/ant_physics.h"
#include "actor/envs/env.h"
#include "actor/envs/mujoco_model.h"
#include "common/rng.h"

namespace dfc::actor {

inline constexpr const char* kAntXyName = "ant-xy-v0";

class AntXyEnv final : public Env {
 public:
  static constexpr int kResampleInterval = 100;
  static constexpr double kHealthyZMin = 0.2, kHealthyZMax = 1.0;

  explicit AntXyEnv(SharedModel model, int max_episode_steps = 0);

  const EnvSpec& spec() const override { return env_spec_; }
  void Reset(std::uint64_t seed, float* obs) override;
  StepResult Step(const float* action, float* obs) override;
  void GetQpos(float* qpos) const override;
  void GetQvel(float* qvel) const override;
  std::int64_t simulator_warnings() const override { return warnings_; }
  int episode_step() const override { return steps_; }

  // For tests and the walker's checks: the commanded direction, and setting it.
  std::array<double, 2> direction() const { return z_; }
  void set_direction(double x, double y);
  std::array<double, 2> xy() const { return {data_->qpos[0], data_->qpos[1]}; }
  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }

 private:
  void DrawDirection();
  void WriteObs(float* obs) const;
  bool Healthy() const;

  EnvSpec env_spec_;
  SharedModel model_;
  DataPtr data_;
  Rng rng_{0};
  std::array<double, 2> z_{1, 0};
  AntPhysics physics_;
  int steps_ = 0;
  bool done_ = true;
  std::int64_t warnings_ = 0;
};

}  // namespace dfc::actor
