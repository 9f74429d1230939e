// The articulated objects of OGBench's scene and puzzle tasks, as MJCF worldbody fragments written
// from OGBench's published numbers (docs/tasks.md, "The manipulation objects"): the push buttons,
// the drawer and the sliding window. Visual meshes are left out; the collision geoms were
// primitives upstream already. Where OGBench takes a moving body's mass from its geoms (visual
// meshes included), the body carries the mass, centre and inertia that MuJoCo 2.2.2 computes for
// OGBench's own model, as an explicit <inertial>, so the fragment's dynamics do not depend on the
// host document's compiler settings. Rotations are written as quaternions of OGBench's Euler
// angles (radians, single-axis), for the same reason.
//
// The fragments go into the robot's <worldbody> after the cubes (ManipMjcf in
// actor/envs/manip_mjcf.h), so their joints follow the cubes' in qpos: scene = button 0, button 1,
// drawer, window; puzzle = button 0 .. rows*cols-1 (tasks::ManipLayout).
//
// Thread-safety: pure functions.
#pragma once

#include <string>

#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

// Names in the fragments (index i appended to the button names).
inline constexpr const char* kButtonJointPrefix = "buttonbox_joint_";  // slide, 0 up .. -0.024
inline constexpr const char* kButtonTopSitePrefix = "btntop_";
inline constexpr const char* kDrawerJoint = "drawer_slide";  // 0 closed .. -0.16 open
inline constexpr const char* kWindowJoint = "window_slide";  // 0 closed .. 0.2 open
inline constexpr const char* kDrawerHandleSite = "drawer_handle_center";
inline constexpr const char* kWindowHandleSite = "window_handle_center";
inline constexpr const char* kDrawerTargetSite = "drawer_handle_center_target";
inline constexpr const char* kWindowTargetSite = "window_handle_center_target";
inline constexpr const char* kDrawerBody = "drawer_link";
inline constexpr const char* kWindowBody = "windowb_a";

// The slide joints' travel (OGBench's ranges).
inline constexpr double kButtonTravel = 0.024;
inline constexpr double kDrawerOpenQ = -0.16;
inline constexpr double kWindowOpenQ = 0.2;

// Puzzle button (r, c) stands at x = 0.425 - 0.05 (rows - 1) + 0.1 r, y = -0.05 (cols - 1) + 0.1 c.
inline constexpr double kPuzzleSpacing = 0.1;
double PuzzleButtonX(int rows, int r);
double PuzzleButtonY(int cols, int c);

// scene: button 0 at (0.58, -0.05), button 1 at (0.58, 0.05) (its top site 4.2 mm lower, as
// upstream's), the drawer at (0.33, -0.42), the window at (0.3, 0.3).
std::string SceneObjectsMjcf();
// puzzle: a rows x cols grid of buttons, index r * cols + c (rows, cols in 1..4).
std::string PuzzleButtonsMjcf(int rows, int cols);
// The objects of `layout` for ManipMjcf: the scene's, the puzzle's grid, or nothing (cubes).
std::string ManipObjectsMjcf(const tasks::ManipLayout& layout);

}  // namespace dfc::actor
