// CubeEnv: OGBench's cube-single / double / triple / quadruple (docs/tasks.md, "The manipulation
// tasks") on ManipEnv: 1-4 cubes (half 0.02 m, 0.07936 kg) on the floor between the walls.
//
//   obs: the 19-D proprio prefix, then per cube (pos - (0.425, 0, 0))·10, its quaternion w x y z
//        as qpos holds it, cos / sin of its yaw: 28 / 37 / 46 / 55 floats.
//   task reset: the task's goal photograph (ManipEnv), then each cube at its init xyz plus
//        U(-0.01, 0.01) in x and y, yaw U(0, 2 pi); the cubes keep the table's order (OGBench
//        permutes them only for its goal-conditioned envs).
//   success: every cube's centre within 0.04 (3-D) of its goal; reward = cubes in place - cubes.
//   data collection: each cube xy ~ U([0.3, 0.55] x [-0.3, 0.3]) (no overlap rejection), z 0.02,
//        yaw U(0, 2 pi); a target: one of the top cubes (no other cube higher and within 0.02 in
//        xy); with probability p_stack when there are at least two top cubes it goes on another
//        top cube (+0.04 z), else to xy ~ U(the same bounds), z 0.02; its yaw ~ U(0, 2 pi).
//   kinematics: the cube envs never call mj_forward after a step (OGBench's do not), so the
//        effector pose in the observation and the next step's controller is one substep (2 ms)
//        stale; the cubes' poses come from qpos and are current.
//
// Thread-safety: none; one instance per thread.
#pragma once

#include "actor/envs/manip_env.h"

namespace dfc::actor {

constexpr double kCubeXyLo[2] = {0.3, -0.3};
constexpr double kCubeXyHi[2] = {0.55, 0.3};

class CubeEnv final : public ManipEnv {
 public:
  explicit CubeEnv(ManipEnvConfig config);

  // The data-collection target cube (OGBench's _target_block).
  int target_cube() const { return info().target_cube; }

 protected:
  void PlaceObjectsAtGoal(const tasks::ManipTask& task) override;
  void PlaceObjectsForTask(const tasks::ManipTask& task) override;
  void PlaceObjectsForCollection() override;
  bool FreshKinematicsAfterStep() const override { return false; }
  void WriteObjectObs(float* obs) const override;
  void FillObjectInfo(ManipInfo* info) const override;
  void SampleNewTarget(double p_stack, ManipInfo* info) override;

 private:
  void SetCube(int i, const Vec3& pos, double yaw);
  void SetTarget(int i, const Vec3& pos, double yaw);

  int cubes_;
  std::array<int, kMaxCubes> mocap_{};
};

// The yaw of a quaternion (w x y z) as OGBench's compute_yaw_radians: in (-pi, pi].
double QuatYaw(const double* quat);

}  // namespace dfc::actor
