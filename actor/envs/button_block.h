// What the scene and the puzzle envs report about their buttons (docs/tasks.md, "The
// manipulation objects"): each button's observation block (one-hot state (2), joint q * 120,
// joint q') and its part of ManipInfo (state, q, the btntop site), read from the layout's button
// joints (tasks::ManipLayout::ButtonQpos).
//
// Thread-safety: immutable after construction; the functions read the mjData they are given.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>

#include "actor/envs/manip_info.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor {

inline constexpr int kButtonObsDim = 4;

class ButtonBlock {
 public:
  // Finds btntop_0 .. btntop_{buttons-1} in `model` (checked: the model is ours).
  ButtonBlock(const mjModel* model, const tasks::ManipLayout& layout);

  // layout.buttons * kButtonObsDim floats.
  void WriteObs(const mjData* d, const std::int64_t* states, float* obs) const;
  void FillInfo(const mjData* d, const std::int64_t* states, ManipInfo* info) const;
  // The joints' positions (layout.buttons contiguous values in qpos).
  const double* Q(const double* qpos) const { return qpos + qpos0_; }
  Vec3 Top(const mjData* d, int button) const;
  int buttons() const { return buttons_; }

 private:
  int buttons_;
  int qpos0_;
  int qvel0_;
  std::array<int, kMaxButtons> top_site_{};
};

}  // namespace dfc::actor
