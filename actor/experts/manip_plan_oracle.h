// ManipPlanOracle: the play datasets' oracle (OGBench's PlanOracle; docs/tasks.md, "Data: play and
// noisy"). Reset builds the plan of the current data-collection target (info.target:
// cube, button, drawer or window; manip_keyframes.h) with its smoothed noise (manip_plan.h);
// SelectAction then follows it open-loop by time: row idx = floor((time - t_reset + 1e-7) /
// 0.05), and the action is (row - [pinch xyz, yaw, opening]) / (.05, .05, .05, .3, 1) clipped to
// [-1, 1] (the yaw difference is not wrapped, as OGBench's). done() turns true once idx reaches
// the plan's last row (that row is still acted on).
//
// The oracle reads only ManipInfo and draws only from the Rng it is given, so an episode is a
// pure function of its seed. After the first few plans Reset allocates nothing; SelectAction never.
// Thread-safety: none; one per thread.
#pragma once

#include "actor/envs/manip_info.h"
#include "actor/experts/manip_keyframes.h"
#include "actor/experts/manip_plan.h"
#include "common/rng.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

struct ManipPlanOptions {
  tasks::ManipFamily family = tasks::ManipFamily::kCube;
  double noise = 0.1;            // OGBench's --noise
  double noise_smoothing = 0.5;  // sigma of the noise filter, in control steps
  double segment_dt = 0.4;       // nominal keyframe spacing (s)
  // Puzzle's presses keep the gripper closed (OGBench: gripper_always_closed=True for puzzle).
  bool gripper_always_closed = false;
};

// The options OGBench's generator uses for `family` (puzzle: the gripper held closed).
ManipPlanOptions DefaultPlanOptions(tasks::ManipFamily family);

class ManipPlanOracle {
 public:
  explicit ManipPlanOracle(const ManipPlanOptions& options);

  void Reset(const ManipInfo& info, Rng& rng);
  void SelectAction(const ManipInfo& info, double action[5]);
  bool done() const { return done_; }

  const Keyframes& keyframes() const { return keyframes_; }
  const ManipPlan& plan() const { return plan_; }

 private:
  ManipPlanOptions options_;
  ArmBounds bounds_;
  Keyframes keyframes_;
  ManipPlan plan_;
  double t_init_ = 0;
  bool done_ = true;
};

}  // namespace dfc::actor
