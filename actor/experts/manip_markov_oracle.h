// ManipMarkovOracle: the noisy datasets' oracle (OGBench's MarkovOracle; docs/tasks.md, "Data: play
// and noisy"): closed-loop, one phase per step chosen from thresholds on the privileged state, for
// the current data-collection target. Every position command goes through shape_diff (a difference
// shorter than min_norm (0.4 m) is stretched to it, so with gain 5 and the clip to
// [-1, 1] the arm moves bang-bang); yaw commands have gain 3.
//   cube (at most 200 steps; OGBench's reset forces 200 even where scene asks for 100):
//     above the cube (0.18 over it, gripper open) until xy within 0.04 -> down to it until
//     within 0.02 -> close until contact > 0.5 -> up to z 0.36 while below 0.16 -> above the
//     target -> down to it until the cube is within 0.02 of the target -> open until contact
//     < 0.1 -> up while below 0.16 -> the final pose; done within 0.04 of it.
//   button (100 steps): above the top (+0.06) until xy within 0.04 -> press to top - 0.022 until
//     the state is the target's -> up to 0.32 while below 0.16 -> the final pose.
//   drawer (75 steps): above the handle (+0.12) -> to it (within 0.03) -> pull / push to the
//     target handle until within 0.01 -> up while below 0.18 -> the final pose (gripper open
//     throughout).
//   window (75 steps): the same with +0.06, the gripper closed while moving, up while below 0.28,
//     and final poses drawn at z >= 0.3.
// done() turns true on reaching the final pose or at the step limit.
//
// Reads only ManipInfo; draws only from the Rng given to Reset. Allocates nothing.
// Thread-safety: none; one per thread.
#pragma once

#include "actor/envs/manip_info.h"
#include "actor/experts/manip_keyframes.h"
#include "common/rng.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

struct ManipMarkovOptions {
  tasks::ManipFamily family = tasks::ManipFamily::kCube;
  double min_norm = 0.4;               // OGBench's --min_norm
  bool gripper_always_closed = false;  // puzzle
};

ManipMarkovOptions DefaultMarkovOptions(tasks::ManipFamily family);

class ManipMarkovOracle {
 public:
  explicit ManipMarkovOracle(const ManipMarkovOptions& options);

  void Reset(const ManipInfo& info, Rng& rng);
  void SelectAction(const ManipInfo& info, double action[5]);
  bool done() const { return done_; }
  // Which branch the last SelectAction took (for tests): cube 1..9, button 1..4, drawer and
  // window 1..5, numbered as OGBench's phases.
  int phase() const { return phase_; }
  int max_steps() const { return max_step_; }
  const Vec3& final_pos() const { return final_pos_; }

 private:
  void Cube(const ManipInfo& info, double a[5]);
  void Button(const ManipInfo& info, double a[5]);
  void Handle(const ManipInfo& info, bool window, double a[5]);
  // a[0..2] = shape_diff(to - from) * 5.
  void MoveToward(const Vec3& to, const Vec3& from, double a[5]) const;

  ManipMarkovOptions options_;
  ArmBounds bounds_;
  ManipTarget target_ = ManipTarget::kCube;
  Vec3 final_pos_{};
  double final_yaw_ = 0;
  int step_ = 0;
  int max_step_ = 0;
  int phase_ = 0;
  bool done_ = true;
};

}  // namespace dfc::actor
