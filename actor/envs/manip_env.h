// ManipEnv: the base of every manipulation env (cube, scene, puzzle; docs/tasks.md, "The
// manipulation robot"): the UR5e + Robotiq 2F-85 of manip_robot_mjcf.h driven by the 5-D action
// of arm_controller.h, with OGBench's step, observation prefix, reward timing and resets. What
// the objects do (where they start, what a press toggles, their observation block, the next
// data-collection target) goes through the virtual hooks below, which the cube, scene and puzzle
// envs implement.
//
// Step(a) (OGBench's manipspace step, success_timing 'pre'):
//   1. reward = Satisfied(s_t) - subtasks, success = the flag the last step (or reset) left,
//      terminated = success (task mode, unless terminate_at_goal is off): judged on the state
//      *before* the action. The flag is false right after a reset, so step 1 never terminates
//      even from a goal state (its reward is still 0 there).
//   2. a is clipped to [-1, 1]; the controller turns it into arm and gripper ctrl (IK).
//   3. the pre-step state is kept (qpos, qvel, button states: what the datasets store);
//      25 mj_step of 0.002 s; mj_rnePostConstraint (the contact feature's cfrc_ext).
//   4. PostStep hook (presses, locks); mj_forward only where FreshKinematicsAfterStep() says so:
//      the cube envs never call it, so their effector pose in the observation (and in the next
//      step's controller) is one substep (2 ms) stale, as OGBench's is.
//   5. the success flag for the next step: every subtask satisfied (tasks::ManipSuccessRule).
// A non-finite action or a state MuJoCo refuses ends the episode as truncated with the state put
// back as before the step, and is counted. Data-collection episodes (ResetForCollection) report
// reward 0 and success false and never terminate: the collectors judge their own targets.
//
// Observation: the 19-D proprio prefix (arm q 0-5, arm q' 6-11, (pinch - (0.425, 0, 0))·10,
// cos / sin yaw, 3·opening, contact) then the object block of WriteObjectObs.
//
// Owns one mjData of the full model (shared read-only by every env of the layout; the scene env
// passes its private copy, whose lock damping it writes: scene_locks.h), the controller (with its
// IK's arm-only mjData) and the Rng (re-seeded by every reset). Reset, ResetForCollection,
// SetNewTarget and Step allocate nothing. Thread-safety: none; one instance per thread (the models
// are shared read-only).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "actor/envs/arm_controller.h"
#include "actor/envs/env.h"
#include "actor/envs/manip_info.h"
#include "actor/envs/mujoco_model.h"
#include "common/rng.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

// The observation's proprio prefix; the largest qpos / qvel of any layout (cube-quadruple: 42).
constexpr int kManipProprioDim = 19;
constexpr int kMaxManipQpos = 42;

struct ManipEnvOptions {
  bool terminate_at_goal = true;  // the collectors turn it off (OGBench's data collection)
  int max_episode_steps = 0;      // 0: the layout's (collectors: 1001)
};

// What an env is built from: its name, its layout and task (1..5), the full model of the layout
// (manip_mjcf.h) and the arm-only model the IK runs on (manip_robot_mjcf.h).
struct ManipEnvConfig {
  std::string name;
  const tasks::ManipLayout* layout = nullptr;
  int task = 1;
  SharedModel model;
  SharedModel arm_model;
  ManipEnvOptions options;
};

class ManipEnv : public Env {
 public:
  explicit ManipEnv(ManipEnvConfig config);
  ~ManipEnv() override = default;

  const EnvSpec& spec() const override { return env_spec_; }
  // Task mode (evaluation): OGBench's reset of the singletask task (manip_env.cc says which of
  // its steps change the start state).
  void Reset(std::uint64_t seed, float* obs) override;
  StepResult Step(const float* action, float* obs) override;
  void GetQpos(float* qpos) const override;
  void GetQvel(float* qvel) const override;
  std::int64_t simulator_warnings() const override { return warnings_; }
  int episode_step() const override { return steps_; }

  // --- data collection (actor/experts/manip_*) ---
  // OGBench's data_collection reset: random arm, objects by PlaceObjectsForCollection, then a
  // first target with p_stack 0.5. Episodes reset this way never terminate (only truncate).
  void ResetForCollection(std::uint64_t seed, float* obs);
  // A new data-collection target (OGBench's set_new_target); refreshes info().
  void SetNewTarget(double p_stack);
  // The privileged state after the last reset / step / SetNewTarget.
  const ManipInfo& info() const { return info_; }
  // layout().buttons values: the button states now, and before the last step (datasets store
  // the pre-step ones beside the pre-step qpos / qvel).
  void GetButtonStates(std::int64_t* states) const;
  void GetPrevButtonStates(std::int64_t* states) const;
  // The state before the last step (after a reset: the reset state), qpos_dim / qvel_dim floats.
  void GetPrevQpos(float* qpos) const;
  void GetPrevQvel(float* qvel) const;

  // --- for tests, benchmarks and subclasses ---
  const tasks::ManipLayout& layout() const { return *layout_; }
  int task() const { return task_; }
  bool collection_mode() const { return collection_; }
  const mjModel* model() const { return model_.get(); }
  // The simulation state (tests place things; mj_forward after a change).
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }
  ArmController& controller() { return controller_; }
  // The pinch site's pose read the way set_control reads it (whatever kinematics mjData holds).
  Vec3 PinchPos() const;
  double PinchYaw() const;

 protected:
  // --- hooks the object envs implement ---
  // Task mode, first half (OGBench's goal photograph): the objects at `task`'s goal.
  virtual void PlaceObjectsAtGoal(const tasks::ManipTask& task) = 0;
  // Task mode, the start: the objects at `task`'s init with the reset noise (rng()).
  virtual void PlaceObjectsForTask(const tasks::ManipTask& task) = 0;
  // Data collection: the objects at random (rng()).
  virtual void PlaceObjectsForCollection() = 0;
  // After the substeps and mj_rnePostConstraint of a step, and after the reset's mj_forward
  // (OGBench's post_step): presses, locks. Default: nothing.
  virtual void PostStep() {}
  // Whether the base calls mj_forward after PostStep (scene / puzzle: yes, their post_step
  // ends in one; cube: no, so the effector pose stays one substep stale).
  virtual bool FreshKinematicsAfterStep() const = 0;
  // The object block: spec().obs_dim - kManipProprioDim floats.
  virtual void WriteObjectObs(float* obs) const = 0;
  // The object part of info() (cubes, buttons, drawer, window); the target fields are
  // SampleNewTarget's and persist between calls.
  virtual void FillObjectInfo(ManipInfo* info) const = 0;
  // Draws the next data-collection target into info's target fields (and the mocap targets).
  virtual void SampleNewTarget(double p_stack, ManipInfo* info) = 0;
  // Task mode: the random-action steps OGBench takes from the goal state before photographing
  // it (cube, scene: 2; puzzle: 5 with the gripper command a[4] = +1).
  virtual int GoalSteps() const { return 2; }
  virtual bool GoalStepsCloseGripper() const { return false; }

  // --- what the hooks may use ---
  Rng& rng() { return rng_; }
  mjData* mutable_data() { return data_.get(); }
  std::int64_t* button_states() { return button_states_.data(); }
  const std::int64_t* button_states() const { return button_states_.data(); }
  const std::int64_t* prev_button_states() const { return prev_button_states_.data(); }
  const double* prev_qpos() const { return prev_qpos_.data(); }
  const tasks::ManipTask& task_spec() const { return *task_spec_; }

 private:
  // OGBench's initialize_arm: pinch ~ U(the layout's arm bounds), yaw ~ U(-pi, pi), IK from home,
  // qpos set, mj_forward.
  void InitializeArm();
  // The common head of both resets: mj_resetData, the arm at home.
  void ResetCommon(std::uint64_t seed);
  // The common tail: pre_step, mj_forward, PostStep, success false, info, obs.
  void FinishReset(float* obs);
  void SavePreStep();
  // One env step of the physics (controller, substeps, post step); false when MuJoCo refused.
  bool Advance(const double* action);
  bool AllSatisfied() const;
  int Satisfied() const;
  void FillInfo();
  void WriteObs(float* obs) const;

  const tasks::ManipLayout* layout_;
  int task_;
  const tasks::ManipTask* task_spec_;
  tasks::ManipSuccessRule rule_;
  ManipEnvOptions options_;
  EnvSpec env_spec_;
  SharedModel model_;
  DataPtr data_;
  ArmController controller_;
  Rng rng_{0};
  ManipInfo info_;
  std::array<std::int64_t, kMaxButtons> button_states_{};
  std::array<std::int64_t, kMaxButtons> prev_button_states_{};
  std::array<double, kMaxManipQpos> prev_qpos_{};
  std::array<double, kMaxManipQpos> prev_qvel_{};
  std::array<double, kMaxManipQpos> saved_qpos_{};  // the reset's goal-photograph restore
  std::array<double, kMaxManipQpos> saved_qvel_{};
  int right_pad_body_ = -1;
  int pinch_site_ = -1;
  bool collection_ = false;
  bool success_ = false;
  int steps_ = 0;
  bool done_ = true;
  std::int64_t warnings_ = 0;
};

}  // namespace dfc::actor
