// The UR5e arm with the Robotiq 2F-85 gripper as MJCF text written from the published numbers
// (docs/tasks.md, "The manipulation robot"): bodies, inertias, joints, armature, the collision
// capsules of the arm, primitive boxes / capsules in place of the gripper links' collision
// meshes, the gripper's tendon `split`, its two connect equalities and its joint equality, the
// contact excludes, the pads, the pinch site and the arm's PD actuators with OGBench's effective
// gains written directly (kp 4500, 4500, 4500, 2000, 2000, 500; kd 400, 400, 400, 100, 100, 100).
// Also the arm alone (no gripper), the model OGBench's differential IK runs on.
//
// Options (both models): timestep 0.002, integrator implicit (MuJoCo 2.2.2 has no implicitfast,
// OGBench's choice; implicit is the closest: actuator kv and joint damping are implicit too),
// cone elliptic, impratio 10, autolimits.
//
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cmath>
#include <string>

namespace dfc::actor {

constexpr double kManipTimestep = 0.002;
constexpr int kManipSubsteps = 25;  // control dt 0.05 s
constexpr int kArmJoints = 6;
constexpr int kGripperQpos = 8;  // r_driver, r_coupler, r_spring, r_follower, then the left four
constexpr int kRightDriverQpos = 6;
// Arm qpos 0-5, gripper 6-13: the objects start here in qpos and qvel alike.
constexpr int kRobotQpos = kArmJoints + kGripperQpos;
constexpr int kArmActuators = 6;     // actuators 0-5: the arm joints' PD position servos
constexpr int kGripperActuator = 6;  // the tendon actuator, ctrl 0 (open) .. 255 (closed)
// OGBench's home pose (shoulder pan, lift, elbow, wrist 1, 2, 3).
constexpr std::array<double, kArmJoints> kArmHome = {-M_PI / 2, -M_PI / 2, M_PI / 2,
                                                     -M_PI / 2, -M_PI / 2, 0};
constexpr std::array<double, kArmJoints> kArmKp = {4500, 4500, 4500, 2000, 2000, 500};
constexpr std::array<double, kArmJoints> kArmKd = {400, 400, 400, 100, 100, 100};

// Site and body names (unprefixed: our MJCF is one document).
inline constexpr const char* kPinchSite = "pinch";
inline constexpr const char* kAttachmentSite = "attachment_site";
inline constexpr const char* kRightPadBody = "right_pad";

// The MJCF pieces of the robot, spliced into a scene by ManipMjcf (manip_mjcf.h): `defaults` goes
// inside <default>, `body` inside <worldbody> (the arm's base at the world origin), the rest in
// their own sections.
struct RobotMjcf {
  std::string defaults;
  std::string body;
  std::string tendon;
  std::string equality;
  std::string contact;
  std::string actuator;
};
RobotMjcf ManipRobotMjcf();

// The <compiler> and <option> lines every manipulation model uses.
std::string ManipOptionsMjcf();

// The UR5e alone with its attachment_site (no gripper, no actuators needed by the IK but kept),
// a complete MJCF document.
std::string Ur5eArmMjcf();

}  // namespace dfc::actor
