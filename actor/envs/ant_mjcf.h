// The MJCF of the ant of D4RL's antmaze and OGBench's antmaze, written from their published
// numbers (docs/tasks.md, "The ant"): a sphere torso on a free joint and four legs along the
// diagonals, each an aux capsule fixed to the torso, a thigh on a hip hinge (z axis, -30..30
// degrees) and a shin on an ankle hinge; joints armature 1, damping 1; geoms density 5, condim 3,
// friction (1, 0.5, 0.5), margin 0.01, solref (0.02, 1), solimp (0.8, 0.8, 0.01); the ant's
// geoms collide with the floor and walls only. Eight motors of gear 30 on ctrl in [-1, 1], so the
// torque is 30 a, in the datasets' actuator order: hip_4, ankle_4, hip_1, ankle_1, hip_2,
// ankle_2, hip_3, ankle_3. Timestep 0.02 s with RK4; the envs step it 5 times per action.
//
// With a maze, every wall cell is a 4 x 4 x 2 box standing on the floor (x = 4j - 4, y = 4i - 4).
#pragma once

#include <array>
#include <string>

#include "common/tasks/maze_maps.h"

namespace dfc::actor {

inline constexpr double kAntTimestep = 0.02;
inline constexpr int kAntFrameSkip = 5;
inline constexpr double kAntGear = 30;
inline constexpr int kAntQpos = 15;  // xyz, quaternion (w, x, y, z), hip_1, ankle_1, ..., ankle_4
inline constexpr int kAntQvel = 14;  // linear and angular velocity, then the 8 joints
inline constexpr int kAntActions = 8;
// The joint each motor drives, as an index into the 8 joint angles (qpos[7 + index]).
inline constexpr std::array<int, kAntActions> kAntMotorJoint = {6, 7, 0, 1, 2, 3, 4, 5};

// `map` may be null: the ant on an open floor.
std::string AntMjcf(const tasks::MazeMap* map);

}  // namespace dfc::actor
