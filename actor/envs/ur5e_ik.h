// Ur5eIk: OGBench's damped-least-squares differential IK (docs/tasks.md, "The manipulation
// robot") on the arm-only model (manip_robot_mjcf.h, Ur5eArmMjcf): from a seed q, up to 20
// iterations of: forward kinematics; the 6-D error of the attachment_site (position, and the
// rotation as mju_quat2Vel of target * conj(current)); stop when both norms are <= 1e-4;
// dq = J^T (J J^T + 1e-12 I)^-1 err; dq scaled so that max |dq_i| <= 45 degrees;
// q = mj_integratePos(q, dq, 1). No nullspace term and no joint limits; q is not wrapped.
//
// Owns the arm-only mjData and every buffer it uses: Solve allocates nothing.
// Thread-safety: none; one instance per thread (the model is shared read-only).
#pragma once

#include <array>
#include <cmath>

#include "actor/envs/mujoco_model.h"

namespace dfc::actor {

class Ur5eIk {
 public:
  static constexpr int kMaxIterations = 20;
  static constexpr double kTolerance = 1e-4;
  static constexpr double kDamping = 1e-12;
  static constexpr double kMaxStep = M_PI / 4;  // 45 degrees

  explicit Ur5eIk(SharedModel arm_model);

  struct Result {
    int iterations = 0;
    bool converged = false;
    double pos_error = 0;  // of the returned q
    double rot_error = 0;
    double max_update = 0;  // the largest |dq_i| any iteration applied (<= kMaxStep)
  };
  // Writes to q the joint angles that put attachment_site at (pos, quat wxyz), starting from q0.
  Result Solve(const double pos[3], const double quat[4], const double q0[6], double q[6]);

  // Forward kinematics of the arm-only model: attachment_site's position and quaternion at q.
  void Fk(const double q[6], double pos[3], double quat[4]);
  const mjModel* model() const { return model_.get(); }

 private:
  // Error of the current data_ kinematics against the target (err = pos 3 ++ rot 3).
  void Error(const double pos[3], const double quat[4], double err[6]) const;

  SharedModel model_;
  DataPtr data_;
  int site_ = -1;
  std::array<double, 3 * 6> jacp_{};
  std::array<double, 3 * 6> jacr_{};
};

}  // namespace dfc::actor
