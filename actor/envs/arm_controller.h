// ArmController: OGBench's set_control (docs/tasks.md, "The manipulation robot"): the 5-D action
// [dx, dy, dz, dyaw, dgrip] in [-1, 1] (scaled by 0.05, 0.05, 0.05, 0.3, 1) becomes the arm's
// 6 position targets (IK of the target pinch pose) and the gripper's ctrl:
//   p, psi = the pinch site's position and yaw as mjData holds them now (no mj_forward here:
//            whatever kinematics the env left, e.g. the cube envs' one-substep-stale pose);
//   target = clip(p + 0.05 a[0:3], (0.25, -0.35, 0.02), (0.6, 0.35, 0.35));
//   yaw    = wrap(psi + 0.3 a[3]) into (-pi, pi]; rotation Rz(yaw) Rx(pi) (the gripper down);
//   T_wa   = T_wp T_pa (T_pa: the pinch-to-attachment transform of the model, measured once);
//   arm ctrl = IK(T_wa) seeded from the arm's qpos;
//   gripper ctrl = 255 clip(clip(q_rdriver / 0.8, 0, 1) + a[4], 0, 1)  (+1 closes).
// Also OGBench's initialize_arm pose solve (a pinch pose from the home pose).
//
// Owns the IK (and so the arm-only mjData). Allocates nothing per call.
// Thread-safety: none; one instance per thread.
#pragma once

#include <array>

#include "actor/envs/manip_info.h"
#include "actor/envs/mujoco_model.h"
#include "actor/envs/ur5e_ik.h"

namespace dfc::actor {

constexpr std::array<double, 5> kActionScale = {0.05, 0.05, 0.05, 0.3, 1.0};
constexpr Vec3 kWorkspaceLo = {0.25, -0.35, 0.02};
constexpr Vec3 kWorkspaceHi = {0.6, 0.35, 0.35};

// The yaw of a rotation matrix (row-major 3x3) as OGBench reads it: atan2(R10, R00), the ZYX yaw.
double YawOfMat(const double* xmat);
// exp(i yaw) wrapped into (-pi, pi].
double WrapAngle(double a);

class ArmController {
 public:
  // `model` is the full model (pinch site, attachment site, right driver); `arm_model` the IK's.
  ArmController(const mjModel* model, SharedModel arm_model);

  // Writes ctrl[0..6] of `d` for the action (5 values, already clipped to [-1, 1]).
  void SetControl(const double action[5], mjData* d);
  // Arm q that puts the pinch at (pos, yaw) with the gripper down, IK from the home pose.
  void SolvePinchPose(const Vec3& pos, double yaw, double q[6]);

  // The last SetControl's target pinch position and yaw (after clipping) and IK result.
  const Vec3& target_pos() const { return target_pos_; }
  double target_yaw() const { return target_yaw_; }
  const Ur5eIk::Result& last_ik() const { return last_ik_; }
  Ur5eIk& ik() { return ik_; }
  // T_pa as measured: translation and quaternion (w x y z) of attachment in the pinch frame.
  const std::array<double, 3>& pa_pos() const { return pa_pos_; }
  const std::array<double, 4>& pa_quat() const { return pa_quat_; }

 private:
  // The attachment pose for a pinch pose (pos, yaw, gripper down).
  void AttachmentPose(const Vec3& pos, double yaw, double apos[3], double aquat[4]) const;

  Ur5eIk ik_;
  int pinch_site_ = -1;
  std::array<double, 3> pa_pos_{};
  std::array<double, 4> pa_quat_{};
  Vec3 target_pos_{};
  double target_yaw_ = 0;
  Ur5eIk::Result last_ik_;
};

}  // namespace dfc::actor
