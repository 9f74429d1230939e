#include "actor/envs/arm_controller.h"

#include <algorithm>
#include <cmath>

#include "actor/envs/manip_robot_mjcf.h"
#include "common/check.h"

namespace dfc::actor {

double YawOfMat(const double* xmat) { return std::atan2(xmat[3], xmat[0]); }

double WrapAngle(double a) {
  const double w = std::remainder(a, 2 * M_PI);  // in [-pi, pi]
  return w <= -M_PI ? w + 2 * M_PI : w;
}

ArmController::ArmController(const mjModel* model, SharedModel arm_model)
    : ik_(std::move(arm_model)) {
  pinch_site_ = mj_name2id(model, mjOBJ_SITE, kPinchSite);
  const int attach = mj_name2id(model, mjOBJ_SITE, kAttachmentSite);
  DFC_CHECK(pinch_site_ >= 0 && attach >= 0)
      << "ArmController needs the manipulation model's pinch and attachment sites";
  // T_pa = T_wp^-1 T_wa, measured on the model (OGBench measures it after compiling); the two
  // sites are rigidly attached, so any configuration gives it.
  DataPtr d = MakeData(model);
  mj_kinematics(model, d.get());
  const double* pp = d->site_xpos + 3 * pinch_site_;
  const double* pa = d->site_xpos + 3 * attach;
  const double diff[3] = {pa[0] - pp[0], pa[1] - pp[1], pa[2] - pp[2]};
  mju_mulMatTVec(pa_pos_.data(), d->site_xmat + 9 * pinch_site_, diff, 3, 3);
  double qp[4], qa[4], qp_conj[4];
  mju_mat2Quat(qp, d->site_xmat + 9 * pinch_site_);
  mju_mat2Quat(qa, d->site_xmat + 9 * attach);
  mju_negQuat(qp_conj, qp);
  mju_mulQuat(pa_quat_.data(), qp_conj, qa);
}

void ArmController::AttachmentPose(const Vec3& pos, double yaw, double apos[3],
                                   double aquat[4]) const {
  // The pinch frame Rz(yaw) Rx(pi): the gripper pointing down.
  const double qz[4] = {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
  const double down[4] = {0, 1, 0, 0};
  double qp[4];
  mju_mulQuat(qp, qz, down);
  double offset[3];
  mju_rotVecQuat(offset, pa_pos_.data(), qp);
  for (int k = 0; k < 3; ++k) apos[k] = pos[k] + offset[k];
  mju_mulQuat(aquat, qp, pa_quat_.data());
}

void ArmController::SetControl(const double action[5], mjData* d) {
  // Read the effector as mjData holds it: no mj_forward (the cube envs' pose is one substep old).
  const double* p = d->site_xpos + 3 * pinch_site_;
  const double yaw = YawOfMat(d->site_xmat + 9 * pinch_site_);
  const double opening = std::clamp(d->qpos[kRightDriverQpos] / 0.8, 0.0, 1.0);
  for (int k = 0; k < 3; ++k) {
    target_pos_[k] =
        std::clamp(p[k] + kActionScale[k] * action[k], kWorkspaceLo[k], kWorkspaceHi[k]);
  }
  target_yaw_ = WrapAngle(yaw + kActionScale[3] * action[3]);
  double apos[3], aquat[4];
  AttachmentPose(target_pos_, target_yaw_, apos, aquat);
  double q[kArmJoints];
  last_ik_ = ik_.Solve(apos, aquat, d->qpos, q);
  for (int j = 0; j < kArmJoints; ++j) d->ctrl[j] = q[j];
  d->ctrl[kGripperActuator] = 255.0 * std::clamp(opening + kActionScale[4] * action[4], 0.0, 1.0);
}

void ArmController::SolvePinchPose(const Vec3& pos, double yaw, double q[6]) {
  double apos[3], aquat[4];
  AttachmentPose(pos, yaw, apos, aquat);
  last_ik_ = ik_.Solve(apos, aquat, kArmHome.data(), q);
}

}  // namespace dfc::actor
