#include "actor/experts/manip_markov_oracle.h"

#include <algorithm>
#include <cmath>

#include "actor/experts/manip_plan.h"

namespace dfc::actor {
namespace {

constexpr double kGainPos = 5;
constexpr double kGainYaw = 3;

double Dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}
double DistXy(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]));
}
Vec3 Plus(const Vec3& a, double dz) { return {a[0], a[1], a[2] + dz}; }

}  // namespace

ManipMarkovOptions DefaultMarkovOptions(tasks::ManipFamily family) {
  ManipMarkovOptions o;
  o.family = family;
  o.gripper_always_closed = family == tasks::ManipFamily::kPuzzle;
  return o;
}

ManipMarkovOracle::ManipMarkovOracle(const ManipMarkovOptions& options)
    : options_(options), bounds_(ManipArmBounds(options.family)) {}

void ManipMarkovOracle::Reset(const ManipInfo& info, Rng& rng) {
  target_ = info.target;
  done_ = false;
  step_ = 0;
  phase_ = 0;
  ArmBounds b = bounds_;
  switch (target_) {
    case ManipTarget::kCube:
      max_step_ = 200;
      break;
    case ManipTarget::kButton:
      max_step_ = 100;
      break;
    case ManipTarget::kDrawer:
      max_step_ = 75;
      break;
    case ManipTarget::kWindow:
      max_step_ = 75;
      b.lo[2] = std::max(b.lo[2], 0.3);  // the window's final poses stay above the frame
      break;
  }
  for (int i = 0; i < 3; ++i) final_pos_[i] = rng.Uniform(b.lo[i], b.hi[i]);
  final_yaw_ = rng.Uniform(-M_PI, M_PI);
}

void ManipMarkovOracle::MoveToward(const Vec3& to, const Vec3& from, double a[5]) const {
  double d[3] = {to[0] - from[0], to[1] - from[1], to[2] - from[2]};
  const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (norm < options_.min_norm) {
    for (double& x : d) x = x / (norm + 1e-6) * options_.min_norm;
  }
  for (int i = 0; i < 3; ++i) a[i] = d[i] * kGainPos;
}

void ManipMarkovOracle::Cube(const ManipInfo& info, double a[5]) {
  const Vec3& eff = info.pinch_pos;
  const int c = info.target_cube;
  const Vec3& block = info.cube_pos[c];
  const double block_yaw = SymmetricYaw(info.yaw, info.cube_yaw[c], 4);
  const Vec3& target = info.target_cube_pos;
  const double target_yaw = SymmetricYaw(info.yaw, info.target_cube_yaw, 4);
  constexpr double kAboveOffset = 0.18, kAboveThreshold = 0.16;
  const bool closed = info.contact > 0.5;
  const bool open = info.contact < 0.1;
  const bool above = eff[2] > kAboveThreshold;
  const bool xy_aligned = DistXy(block, eff) <= 0.04;
  const bool pos_aligned = Dist(block, eff) <= 0.02;
  const bool target_xy_aligned = DistXy(target, block) <= 0.04;
  const bool target_pos_aligned = Dist(target, block) <= 0.02;
  const bool final_aligned = Dist(final_pos_, eff) <= 0.04;
  if (!target_pos_aligned) {
    if (!xy_aligned) {
      phase_ = 1;  // above the cube
      MoveToward(Plus(block, kAboveOffset), eff, a);
      a[3] = (block_yaw - info.yaw) * kGainYaw;
      a[4] = -1;
    } else if (!pos_aligned) {
      phase_ = 2;  // down to it
      MoveToward(block, eff, a);
      a[3] = (block_yaw - info.yaw) * kGainYaw;
      a[4] = -1;
    } else if (!closed) {
      phase_ = 3;  // grasp
      MoveToward(block, eff, a);
      a[3] = (block_yaw - info.yaw) * kGainYaw;
      a[4] = 1;
    } else if (!above && !target_xy_aligned) {
      phase_ = 4;  // lift
      MoveToward({block[0], block[1], kAboveOffset * 2}, eff, a);
      a[3] = (target_yaw - block_yaw) * kGainYaw;
      a[4] = 1;
    } else if (above && !target_xy_aligned) {
      phase_ = 5;  // above the target
      MoveToward(Plus(target, kAboveOffset), eff, a);
      a[3] = (target_yaw - block_yaw) * kGainYaw;
      a[4] = 1;
    } else {
      phase_ = 6;  // down to the target
      MoveToward(target, eff, a);
      a[3] = (target_yaw - block_yaw) * kGainYaw;
      a[4] = 1;
    }
  } else {
    if (!open) {
      phase_ = 7;  // release
      MoveToward(target, eff, a);
      a[3] = (target_yaw - block_yaw) * kGainYaw;
      a[4] = -1;
    } else if (!above) {
      phase_ = 8;  // up
      MoveToward({block[0], block[1], kAboveThreshold * 2}, eff, a);
      a[3] = (final_yaw_ - info.yaw) * kGainYaw;
      a[4] = -1;
    } else {
      phase_ = 9;  // the final pose
      MoveToward(final_pos_, eff, a);
      a[3] = (final_yaw_ - info.yaw) * kGainYaw;
      a[4] = -1;
    }
    if (final_aligned) done_ = true;
  }
}

void ManipMarkovOracle::Button(const ManipInfo& info, double a[5]) {
  const Vec3& eff = info.pinch_pos;
  const Vec3 hover = Plus(info.target_button_top, 0.06);
  const Vec3 bottom = Plus(info.target_button_top, -0.022);
  constexpr double kAboveThreshold = 0.16;
  const bool above = eff[2] > kAboveThreshold;
  const bool xy_aligned = DistXy(hover, eff) <= 0.04;
  const bool achieved = info.button_state[info.target_button] == info.target_button_state;
  const bool final_aligned = Dist(final_pos_, eff) <= 0.04;
  const double grip = options_.gripper_always_closed ? 1 : -1;
  if (!achieved) {
    phase_ = xy_aligned ? 2 : 1;  // above the button, then press it (gripper closed)
    MoveToward(xy_aligned ? bottom : hover, eff, a);
    a[4] = 1;
  } else {
    if (!above) {
      phase_ = 3;  // release the button
      MoveToward({hover[0], hover[1], kAboveThreshold * 2}, eff, a);
    } else {
      phase_ = 4;  // the final pose
      MoveToward(final_pos_, eff, a);
    }
    a[3] = (final_yaw_ - info.yaw) * kGainYaw;
    a[4] = grip;
    if (final_aligned) done_ = true;
  }
}

void ManipMarkovOracle::Handle(const ManipInfo& info, bool window, double a[5]) {
  const Vec3& eff = info.pinch_pos;
  const Vec3& handle = window ? info.window_handle : info.drawer_handle;
  const double handle_yaw =
      SymmetricYaw(info.yaw, window ? info.window_handle_yaw : info.drawer_handle_yaw, 2);
  const Vec3& target = window ? info.target_window_handle : info.target_drawer_handle;
  const double above_offset = window ? 0.06 : 0.12;
  const double above_threshold = window ? 0.28 : 0.18;
  const bool above = eff[2] > above_threshold;
  const bool xy_aligned = DistXy(handle, eff) <= 0.04;
  const bool pos_aligned = Dist(handle, eff) <= 0.03;
  const bool target_aligned = Dist(target, handle) <= 0.01;
  const bool final_aligned = Dist(final_pos_, eff) <= 0.04;
  a[4] = -1;
  if (!target_aligned) {
    if (!xy_aligned) {
      phase_ = 1;  // above the handle
      MoveToward(Plus(handle, above_offset), eff, a);
    } else if (!pos_aligned) {
      phase_ = 2;  // to the handle
      MoveToward(handle, eff, a);
    } else {
      phase_ = 3;  // pull / push it to the target (the window's with the gripper closed)
      MoveToward(target, eff, a);
      if (window) a[4] = 1;
    }
    a[3] = (handle_yaw - info.yaw) * kGainYaw;
  } else {
    phase_ = above ? 5 : 4;  // up, then the final pose
    MoveToward(above ? final_pos_ : Vec3{handle[0], handle[1], above_threshold * 2}, eff, a);
    a[3] = (final_yaw_ - info.yaw) * kGainYaw;
    if (final_aligned) done_ = true;
  }
}

void ManipMarkovOracle::SelectAction(const ManipInfo& info, double action[5]) {
  for (int i = 0; i < 5; ++i) action[i] = 0;
  switch (target_) {
    case ManipTarget::kCube:
      Cube(info, action);
      break;
    case ManipTarget::kButton:
      Button(info, action);
      break;
    case ManipTarget::kDrawer:
      Handle(info, false, action);
      break;
    case ManipTarget::kWindow:
      Handle(info, true, action);
      break;
  }
  for (int i = 0; i < 5; ++i) action[i] = std::clamp(action[i], -1.0, 1.0);
  if (++step_ == max_step_) done_ = true;
}

}  // namespace dfc::actor
