#include "actor/experts/manip_plan_oracle.h"

#include <algorithm>
#include <cmath>

namespace dfc::actor {

ManipPlanOptions DefaultPlanOptions(tasks::ManipFamily family) {
  ManipPlanOptions o;
  o.family = family;
  o.gripper_always_closed = family == tasks::ManipFamily::kPuzzle;
  return o;
}

ManipPlanOracle::ManipPlanOracle(const ManipPlanOptions& options)
    : options_(options), bounds_(ManipArmBounds(options.family)) {}

void ManipPlanOracle::Reset(const ManipInfo& info, Rng& rng) {
  const double dt = options_.segment_dt;
  switch (info.target) {
    case ManipTarget::kCube:
      keyframes_ = CubeKeyframes(info, bounds_, dt, rng);
      break;
    case ManipTarget::kButton:
      keyframes_ = ButtonKeyframes(info, bounds_, dt, options_.gripper_always_closed, rng);
      break;
    case ManipTarget::kDrawer:
      keyframes_ = DrawerKeyframes(info, bounds_, dt, rng);
      break;
    case ManipTarget::kWindow:
      keyframes_ = WindowKeyframes(info, bounds_, dt, rng);
      break;
  }
  plan_.Build(keyframes_.k.data(), keyframes_.count, options_.noise, options_.noise_smoothing, rng);
  t_init_ = info.time;
  done_ = false;
}

void ManipPlanOracle::SelectAction(const ManipInfo& info, double action[5]) {
  const int last = plan_.size() - 1;
  int idx = static_cast<int>(std::floor((info.time - t_init_ + 1e-7) / kManipControlDt));
  if (idx >= last) {
    idx = last;
    done_ = true;
  }
  idx = std::max(idx, 0);
  const ManipPlan::Row& row = plan_.row(idx);
  const double state[5] = {info.pinch_pos[0], info.pinch_pos[1], info.pinch_pos[2], info.yaw,
                           info.opening};
  for (int i = 0; i < 5; ++i) {
    action[i] = std::clamp((row[i] - state[i]) / kManipActionScale[i], -1.0, 1.0);
  }
}

}  // namespace dfc::actor
