#include "actor/envs/ur5e_ik.h"

#include <algorithm>
#include <cmath>

#include "actor/envs/manip_robot_mjcf.h"
#include "common/check.h"

namespace dfc::actor {
namespace {

double Norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace

Ur5eIk::Ur5eIk(SharedModel arm_model)
    : model_(std::move(arm_model)), data_(MakeData(model_.get())) {
  DFC_CHECK(model_->nq == kArmJoints && model_->nv == kArmJoints)
      << "Ur5eIk needs the arm-only model (Ur5eArmMjcf)";
  site_ = mj_name2id(model_.get(), mjOBJ_SITE, kAttachmentSite);
  DFC_CHECK(site_ >= 0) << "the arm-only model has no " << kAttachmentSite;
}

void Ur5eIk::Error(const double pos[3], const double quat[4], double err[6]) const {
  const mjData* d = data_.get();
  for (int k = 0; k < 3; ++k) err[k] = pos[k] - d->site_xpos[3 * site_ + k];
  double site_quat[4], site_conj[4], diff[4];
  mju_mat2Quat(site_quat, d->site_xmat + 9 * site_);
  mju_negQuat(site_conj, site_quat);
  mju_mulQuat(diff, quat, site_conj);
  mju_quat2Vel(err + 3, diff, 1.0);
}

Ur5eIk::Result Ur5eIk::Solve(const double pos[3], const double quat[4], const double q0[6],
                             double q[6]) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  for (int j = 0; j < kArmJoints; ++j) d->qpos[j] = q0[j];
  Result result;
  double err[6];
  for (int iter = 0; iter < kMaxIterations; ++iter) {
    mj_kinematics(m, d);
    mj_comPos(m, d);  // mj_jacSite needs the com-based frames
    Error(pos, quat, err);
    result.pos_error = Norm3(err);
    result.rot_error = Norm3(err + 3);
    if (result.pos_error <= kTolerance && result.rot_error <= kTolerance) {
      result.converged = true;
      break;
    }
    mj_jacSite(m, d, jacp_.data(), jacr_.data(), site_);
    // J (6x6, row-major: 3 position rows, 3 rotation rows); dq = J^T (J J^T + damping I)^-1 err.
    double jac[36];
    for (int k = 0; k < 18; ++k) {
      jac[k] = jacp_[k];
      jac[18 + k] = jacr_[k];
    }
    double h[36];
    mju_mulMatMatT(h, jac, jac, 6, 6, 6);
    for (int k = 0; k < 6; ++k) h[7 * k] += kDamping;
    double y[6];
    // H is symmetric positive (semi)definite: Cholesky with the damping as its floor.
    mju_cholFactor(h, 6, mjMINVAL);
    mju_cholSolve(y, h, err, 6);
    double dq[6];
    mju_mulMatTVec(dq, jac, y, 6, 6);
    double max_step = 0;
    for (double v : dq) max_step = std::max(max_step, std::abs(v));
    if (max_step > kMaxStep) {
      for (double& v : dq) v *= kMaxStep / max_step;
    }
    for (double v : dq) result.max_update = std::max(result.max_update, std::abs(v));
    mj_integratePos(m, d->qpos, dq, 1.0);
    result.iterations = iter + 1;
  }
  if (!result.converged) {
    // The loop ended on an update: the returned q's own error.
    mj_kinematics(m, d);
    Error(pos, quat, err);
    result.pos_error = Norm3(err);
    result.rot_error = Norm3(err + 3);
  }
  for (int j = 0; j < kArmJoints; ++j) q[j] = d->qpos[j];
  return result;
}

void Ur5eIk::Fk(const double q[6], double pos[3], double quat[4]) {
  mjData* d = data_.get();
  for (int j = 0; j < kArmJoints; ++j) d->qpos[j] = q[j];
  mj_kinematics(model_.get(), d);
  for (int k = 0; k < 3; ++k) pos[k] = d->site_xpos[3 * site_ + k];
  mju_mat2Quat(quat, d->site_xmat + 9 * site_);
}

}  // namespace dfc::actor
