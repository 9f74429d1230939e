// SceneEnv: OGBench's scene (docs/tasks.md, "The manipulation tasks" and "The manipulation
// objects") on ManipEnv: one cube, two buttons, the drawer and the window
// (actor/envs/manip_objects_mjcf.h); qpos 14-20 the cube, 21 / 22 the buttons, 23 the drawer,
// 24 the window.
//
//   obs (40): the 19-D proprio prefix; the cube ((pos - (0.425, 0, 0))·10, quaternion, cos / sin
//        yaw); per button one-hot state, q·120, q'; drawer q·18, q'; window q·15, q'.
//   step: after the substeps, (task mode) a cube that left the workspace by more than 0.2 m is
//        put back at random (OGBench's numerical-instability guard); then the presses (a step
//        that takes a button's joint across -0.02 downwards toggles it), then the locks (button 0
//        in state 0 locks the drawer, button 1 the window: damping 1e6 instead of 2), then
//        mj_forward, so the observation's kinematics are fresh.
//   task reset: the task's goal photograph (ManipEnv), then the cube at init + U(+-0.01) in xy
//        with yaw U(0, 2 pi), the buttons at init, drawer / window at init + U(+-0.01) clipped
//        to their ranges.
//   data collection: cube xy ~ U([0.3, 0.45] x [-0.07, 0.18]), buttons U{0, 1}, drawer
//        U(-0.16, 0), window U(0, 0.2); targets as OGBench's set_new_target: the kind with
//        weights (cube 1 if it is not in the drawer, button 1, drawer / window 0.25 when locked
//        else 1); a cube target in the open drawer (q < -0.12) with probability 0.3, else
//        uniform; a button's next state; the drawer / window to the other end. The target
//        fields start at OGBench's initial values on every collection reset (upstream keeps them
//        across episodes; ours is a function of the seed).
//
// The locks write the model's damping, so the env steps a private copy of the scene model made
// at construction (actor/envs/scene_locks.h); the copy also carries the target sites it moves.
//
// Thread-safety: none; one instance per thread.
#pragma once

#include <array>
#include <memory>

#include "actor/envs/button_block.h"
#include "actor/envs/manip_env.h"
#include "actor/envs/scene_locks.h"

namespace dfc::actor {

// OGBench's scene sampling bounds (object and target xy) and the drawer's cube target.
constexpr double kSceneXyLo[2] = {0.3, -0.07};
constexpr double kSceneXyHi[2] = {0.45, 0.18};
constexpr Vec3 kDrawerCenter = {0.33, -0.24, 0.066};

namespace internal {
// Base-from-member: the scene's private model exists before ManipEnv, which steps it.
struct SceneModelCopy {
  explicit SceneModelCopy(const mjModel* shared);
  std::shared_ptr<mjModel> own;
};
}  // namespace internal

class SceneEnv final : private internal::SceneModelCopy, public ManipEnv {
 public:
  // config.model: the shared scene model (ManipMjcf(layout, SceneObjectsMjcf())); the env copies
  // it.
  explicit SceneEnv(ManipEnvConfig config);

  // Whether a cube at `pos` is inside the drawer (OGBench's _is_in_drawer: a box that moves with
  // the drawer's handle).
  bool InDrawer(const Vec3& pos) const;
  // The damping the private model's drawer / window slides have now (for tests).
  double drawer_damping() const;
  double window_damping() const;

 protected:
  void PlaceObjectsAtGoal(const tasks::ManipTask& task) override;
  void PlaceObjectsForTask(const tasks::ManipTask& task) override;
  void PlaceObjectsForCollection() override;
  void PostStep() override;
  bool FreshKinematicsAfterStep() const override { return true; }
  void WriteObjectObs(float* obs) const override;
  void FillObjectInfo(ManipInfo* info) const override;
  void SampleNewTarget(double p_stack, ManipInfo* info) override;

 private:
  void SetCube(const Vec3& pos, double yaw);
  void SetCubeTarget(const Vec3& pos, double yaw);
  void SetDrawerTarget(double q);
  void SetWindowTarget(double q);
  void ApplyLocks();
  Vec3 SiteXpos(int site) const;

  SceneLocks locks_;
  ButtonBlock buttons_;
  int mocap_ = -1;
  int drawer_site_ = -1, window_site_ = -1;
  int drawer_target_site_ = -1, window_target_site_ = -1;
  // The data-collection target (OGBench's _target_*; the cube's is the mocap marker).
  ManipTarget target_ = ManipTarget::kCube;
  int target_button_ = 0;
  std::array<std::int64_t, 2> target_button_states_{};  // stale entries included, as upstream's
  double target_drawer_q_ = 0, target_window_q_ = 0;
};

}  // namespace dfc::actor
