#include "actor/experts/manip_keyframes.h"

#include <cmath>

namespace dfc::actor {

ArmBounds ManipArmBounds(tasks::ManipFamily family) {
  switch (family) {
    case tasks::ManipFamily::kCube:
      return {{0.25, -0.35, 0.20}, {0.6, 0.35, 0.35}};
    case tasks::ManipFamily::kScene:
      return {{0.25, -0.2, 0.20}, {0.6, 0.2, 0.35}};
    case tasks::ManipFamily::kPuzzle:
      break;
  }
  return {{0.25, -0.2, 0.20}, {0.6, 0.2, 0.25}};
}

namespace {

Keyframe Pose(const Vec3& pos, double yaw) {
  Keyframe k;
  k.pos = pos;
  k.yaw = yaw;
  return k;
}

Keyframe Above(Keyframe k, double dz) {
  k.pos[2] += dz;
  return k;
}

// The subtask's end: a random pose in the arm bounds (drawn first, as OGBench's reset does).
Keyframe FinalPose(const ArmBounds& b, Rng& rng) {
  Vec3 pos;
  for (int i = 0; i < 3; ++i) pos[i] = rng.Uniform(b.lo[i], b.hi[i]);
  return Pose(pos, rng.Uniform(-M_PI, M_PI));
}

Keyframe Initial(const ManipInfo& info) { return Pose(info.pinch_pos, info.yaw); }

// Cumulative times from the segment lengths (in units of dt), each but the first jittered by
// U(-1, 1) * dt * jitter.
void SetTimes(Keyframes& f, const double* segments, double dt, double jitter, Rng& rng) {
  f.k[0].t = 0;
  double t = 0;
  for (int i = 1; i < f.count; ++i) {
    t += segments[i - 1] * dt;
    f.k[i].t = t;
  }
  for (int i = 1; i < f.count; ++i) f.k[i].t += rng.Uniform(-1, 1) * dt * jitter;
}

// The grasp flips at each keyframe named in `flips` (OGBench's `g = 1 - g`), starting at `g`.
void SetGrasps(Keyframes& f, std::initializer_list<int> flips, double g) {
  for (int i = 0; i < f.count; ++i) {
    for (int flip : flips) {
      if (i == flip) g = 1 - g;
    }
    f.k[i].grasp = g;
  }
}

Keyframes HandleKeyframes(const ManipInfo& info, const Vec3& handle, double handle_yaw,
                          const Vec3& target, double above, const ArmBounds& bounds, double dt,
                          Rng& rng) {
  const Keyframe final_pose = FinalPose(bounds, rng);
  const Keyframe initial = Initial(info);
  const double yaw = SymmetricYaw(Yaw2Pi(initial.yaw), Yaw2Pi(handle_yaw), 2);
  const Keyframe at_handle = Pose(handle, yaw);
  const Keyframe at_target = Pose(target, yaw);
  Keyframes f;
  f.count = 8;
  f.k[0] = initial;
  f.k[1] = Above(at_handle, above);  // approach
  f.k[2] = at_handle;                // grasp_start
  f.k[3] = at_handle;                // grasp_end
  f.k[4] = at_target;                // move
  f.k[5] = at_target;                // release
  f.k[6] = Above(at_target, above);  // clearance
  f.k[7] = final_pose;
  const double segments[] = {1, 0.5, 0.5, 0.5, 0.5, 0.5, 1};
  SetTimes(f, segments, dt, 0.1, rng);
  SetGrasps(f, {3, 5}, 0);
  return f;
}

}  // namespace

Keyframes CubeKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt, Rng& rng) {
  const Keyframe final_pose = FinalPose(bounds, rng);
  const int c = info.target_cube;
  Keyframes f;
  f.count = 11;
  f.k[kCubeInitial] = Initial(info);
  const Keyframe block =
      Pose(info.cube_pos[c], SymmetricYaw(Yaw2Pi(info.yaw), Yaw2Pi(info.cube_yaw[c]), 4));
  f.k[kCubePick] = Above(block, 0.1 + rng.Uniform(0, 0.1));
  f.k[kCubePickStart] = block;
  f.k[kCubePickEnd] = block;
  f.k[kCubePostpick] = f.k[kCubePick];
  const Keyframe goal = Pose(info.target_cube_pos, SymmetricYaw(Yaw2Pi(f.k[kCubePostpick].yaw),
                                                                Yaw2Pi(info.target_cube_yaw), 4));
  f.k[kCubePlace] = Above(goal, 0.1 + rng.Uniform(0, 0.1));
  f.k[kCubePlaceStart] = goal;
  f.k[kCubePlaceEnd] = goal;
  f.k[kCubePostplace] = f.k[kCubePlace];
  f.k[kCubeFinal] = final_pose;
  Keyframe mid = ScrewMidpoint(f.k[kCubePostpick], f.k[kCubePlace]);
  mid.pos[2] = f.k[kCubeInitial].pos[2];
  mid.pos[0] += rng.Uniform(-0.1, 0.1);
  mid.pos[1] += rng.Uniform(-0.1, 0.1);
  mid.pos[2] += rng.Uniform(0, 0.2);
  f.k[kCubeClearance] = mid;
  const double segments[] = {1, 1.5, 1, 1, 1, 1, 1.5, 1, 1, 1};
  SetTimes(f, segments, dt, 0.2, rng);
  SetGrasps(f, {kCubePickEnd, kCubePlaceEnd}, 0);
  return f;
}

Keyframes ButtonKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt,
                          bool gripper_always_closed, Rng& rng) {
  const Keyframe final_pose = FinalPose(bounds, rng);
  // OGBench's quirk: the button pose's yaw is its top's x coordinate (button_plan.py).
  const Keyframe top = Pose(info.target_button_top, info.target_button_top[0]);
  Keyframes f;
  f.count = 5;
  f.k[0] = Initial(info);
  f.k[1] = Above(top, 0.06);    // press_start
  f.k[2] = Above(top, -0.025);  // press
  f.k[3] = f.k[1];              // press_end
  f.k[4] = final_pose;
  double d2 = 0;
  for (int i = 0; i < 3; ++i)
    d2 += (f.k[0].pos[i] - f.k[1].pos[i]) * (f.k[0].pos[i] - f.k[1].pos[i]);
  const double segments[] = {0.5 + 4 * std::sqrt(d2), 0.8, 0.8, 1.25};
  SetTimes(f, segments, dt, 0.1, rng);
  if (gripper_always_closed) {
    SetGrasps(f, {}, 1);
  } else {
    SetGrasps(f, {1, 4}, 0);
  }
  return f;
}

Keyframes DrawerKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt, Rng& rng) {
  return HandleKeyframes(info, info.drawer_handle, info.drawer_handle_yaw,
                         info.target_drawer_handle, 0.12, bounds, dt, rng);
}

Keyframes WindowKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt, Rng& rng) {
  return HandleKeyframes(info, info.window_handle, info.window_handle_yaw,
                         info.target_window_handle, 0.06, bounds, dt, rng);
}

}  // namespace dfc::actor
