// ManipInfo: the privileged state of a manipulation env after a reset or a step (OGBench's
// `info`: proprio/*, privileged/*, the current data-collection target), the one thing the
// oracles (actor/experts/manip_*_oracle.h) read and the collector stores beside the observation.
// Fixed-size arrays, so filling it allocates nothing.
//
// Thread-safety: a plain value.
#pragma once

#include <array>
#include <cstdint>

namespace dfc::actor {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // w x y z

constexpr int kMaxCubes = 4;
constexpr int kMaxButtons = 16;

// What the current data-collection target asks for (OGBench's privileged/target_task).
enum class ManipTarget { kCube, kButton, kDrawer, kWindow };

struct ManipInfo {
  // The effector (OGBench's proprio/*): the pinch site, its yaw (atan2 of its rotation, in
  // (-pi, pi]), the gripper opening clip(q_right_driver / 0.8, 0, 1) and the right pad's contact
  // feature clip(|cfrc_ext| / 50, 0, 1).
  Vec3 pinch_pos{};
  double yaw = 0;
  double opening = 0;
  double contact = 0;
  double time = 0;  // mjData.time

  int cubes = 0;
  std::array<Vec3, kMaxCubes> cube_pos{};
  std::array<Quat, kMaxCubes> cube_quat{};
  std::array<double, kMaxCubes> cube_yaw{};  // in [0, 2 pi) as OGBench's get_yaw

  int buttons = 0;
  std::array<int, kMaxButtons> button_state{};
  std::array<double, kMaxButtons> button_q{};  // the slide joint: 0 up, -0.024 fully pressed
  std::array<Vec3, kMaxButtons> button_top{};  // the btntop site

  // scene only
  double drawer_q = 0, window_q = 0;
  Vec3 drawer_handle{}, window_handle{};
  double drawer_handle_yaw = 0, window_handle_yaw = 0;

  // The data-collection target (set_new_target): which kind and which object, and where it
  // should go.
  ManipTarget target = ManipTarget::kCube;
  int target_cube = 0;
  Vec3 target_cube_pos{};
  double target_cube_yaw = 0;
  int target_button = 0;
  int target_button_state = 0;
  Vec3 target_button_top{};
  double target_drawer_q = 0, target_window_q = 0;
  Vec3 target_drawer_handle{}, target_window_handle{};
};

}  // namespace dfc::actor
