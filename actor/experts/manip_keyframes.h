// The keyframes of the play oracle's four subtasks (OGBench's cube / button / drawer / window
// plans; docs/tasks.md "Data: play and noisy"), from the privileged state of the subtask's
// start. Each ends at a random final pose (pinch ~ U(the family's arm bounds), yaw ~ U(-pi, pi)),
// and every keyframe time but the first gets a uniform jitter. `dt` is the nominal segment
// length (0.4 s).
//   cube:   initial, pick (0.1 + U(0, 0.1) above the cube), pick_start = pick_end (the cube),
//           postpick, clearance (the screw midpoint of postpick and place at the initial height,
//           + U([-.1, -.1, 0], [.1, .1, .2])), place, place_start = place_end (the goal),
//           postplace, final; times dt, 1.5 dt, dt, ..., jitter U(+-0.2 dt); grasp 1 from
//           pick_end through place_start. Yaws are the cube's symmetric yaw nearest the gripper's.
//   button: initial, press_start (0.06 above the top), press (0.025 below it), press_end, final;
//           times dt (0.5 + 4 |initial - press_start|), +0.8 dt, +0.8 dt, +1.25 dt, jitter
//           U(+-0.1 dt); grasp 1 from press_start to press_end (always 1 when the gripper is held
//           closed: puzzle). OGBench's quirk kept: the button keyframes' yaw is the top's x.
//   drawer / window: initial, approach (0.12 / 0.06 above the handle), grasp_start = grasp_end
//           (the handle), move = release (the target handle), clearance (above it), final;
//           times dt, then 0.5 dt five times, then dt, jitter U(+-0.1 dt); grasp 1 at grasp_end
//           and move. Both handle yaws are the handle's (half-turn symmetric) yaw now.
//
// Thread-safety: pure functions of their arguments and the Rng they are given.
#pragma once

#include <array>

#include "actor/envs/manip_info.h"
#include "actor/experts/manip_plan.h"
#include "common/rng.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

// Where the oracles' final poses are drawn (OGBench's arm sampling bounds per family).
struct ArmBounds {
  Vec3 lo{}, hi{};
};
ArmBounds ManipArmBounds(tasks::ManipFamily family);

constexpr int kMaxKeyframes = 11;
struct Keyframes {
  std::array<Keyframe, kMaxKeyframes> k{};
  int count = 0;
};

// The cube plan's keyframe names, in order (tests index them).
enum CubeKeyframe {
  kCubeInitial,
  kCubePick,
  kCubePickStart,
  kCubePickEnd,
  kCubePostpick,
  kCubeClearance,
  kCubePlace,
  kCubePlaceStart,
  kCubePlaceEnd,
  kCubePostplace,
  kCubeFinal,
};

Keyframes CubeKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt, Rng& rng);
Keyframes ButtonKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt,
                          bool gripper_always_closed, Rng& rng);
Keyframes DrawerKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt, Rng& rng);
Keyframes WindowKeyframes(const ManipInfo& info, const ArmBounds& bounds, double dt, Rng& rng);

}  // namespace dfc::actor
