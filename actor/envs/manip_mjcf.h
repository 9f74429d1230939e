// The MJCF of one manipulation scene (docs/tasks.md, "The manipulation tasks"): the floor plane
// at z = 0, the four cube-only walls, the UR5e + 2F-85 (manip_robot_mjcf.h; world frame = the
// arm's base frame), the layout's cubes with their mocap targets, then `objects_xml` (buttons,
// drawer, window: worldbody elements), so that qpos holds arm 0-5, gripper 6-13, the cubes
// (7 each), then the objects in the order objects_xml declares them (manip_tasks.h's
// ManipLayout).
//
// Collision bits: the walls are contype 0 conaffinity 2 and the cubes contype 3 conaffinity 1,
// so only the cubes hit the walls; the robot, floor and objects are contype = conaffinity = 1.
// The mocap targets never collide.
//
// Thread-safety: pure function.
#pragma once

#include <string>

#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

constexpr double kCubeHalf = 0.02;
constexpr double kCubeDensity = 1240;  // 0.07936 kg

// Body / joint / mocap names of cube i: "object_i", "object_joint_i", "object_target_i".
std::string ManipMjcf(const tasks::ManipLayout& layout, const std::string& objects_xml);

}  // namespace dfc::actor
