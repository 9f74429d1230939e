// PuzzleEnv: OGBench's puzzle-3x3 / 4x4 (docs/tasks.md, "The manipulation tasks" and "The puzzle
// rule") on ManipEnv: a rows x cols grid of buttons 0.1 m apart (actor/envs/manip_objects_mjcf.h),
// qpos 14.. the buttons' slides, no cube, no locks.
//
//   obs (55 / 83): the 19-D proprio prefix, then per button one-hot state, q·120, q'.
//   step: after the substeps, the presses (a step that takes a button's joint across -0.02
//        downwards) toggle the button and its four grid neighbours (tasks::ToggleLightsOut);
//        then mj_forward, so the observation's kinematics are fresh.
//   task reset: the goal photograph (ManipEnv: 5 random steps with the gripper closed, a[4] =
//        +1), then the buttons at the task's init.
//   data collection: every button U{0, 1}; a target: a random button, its next state.
//
// Thread-safety: none; one instance per thread.
#pragma once

#include <array>
#include <cstdint>

#include "actor/envs/button_block.h"
#include "actor/envs/manip_env.h"

namespace dfc::actor {

class PuzzleEnv final : public ManipEnv {
 public:
  explicit PuzzleEnv(ManipEnvConfig config);

 protected:
  void PlaceObjectsAtGoal(const tasks::ManipTask& task) override;
  void PlaceObjectsForTask(const tasks::ManipTask& task) override;
  void PlaceObjectsForCollection() override;
  void PostStep() override;
  bool FreshKinematicsAfterStep() const override { return true; }
  void WriteObjectObs(float* obs) const override;
  void FillObjectInfo(ManipInfo* info) const override;
  void SampleNewTarget(double p_stack, ManipInfo* info) override;
  int GoalSteps() const override { return 5; }
  bool GoalStepsCloseGripper() const override { return true; }

 private:
  ButtonBlock buttons_;
  int target_button_ = 0;
  // OGBench's _target_button_states (task mode: the goal; collection: stale except the target).
  std::array<std::int64_t, kMaxButtons> target_states_{};
};

}  // namespace dfc::actor
