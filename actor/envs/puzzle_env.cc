#include "actor/envs/puzzle_env.h"

#include <algorithm>

#include "actor/envs/button_mechanics.h"
#include "common/check.h"

namespace dfc::actor {

PuzzleEnv::PuzzleEnv(ManipEnvConfig config)
    : ManipEnv(std::move(config)), buttons_(model(), layout()) {
  DFC_CHECK(layout().family == tasks::ManipFamily::kPuzzle && layout().cubes == 0 &&
            layout().buttons == layout().puzzle_rows * layout().puzzle_cols)
      << "PuzzleEnv on the layout " << layout().scene;
}

void PuzzleEnv::PlaceObjectsAtGoal(const tasks::ManipTask& task) {
  for (int i = 0; i < buttons_.buttons(); ++i) button_states()[i] = task.button_goal[i];
}

void PuzzleEnv::PlaceObjectsForTask(const tasks::ManipTask& task) {
  for (int i = 0; i < buttons_.buttons(); ++i) {
    button_states()[i] = task.button_init[i];
    target_states_[i] = task.button_goal[i];
  }
  target_button_ = 0;
}

void PuzzleEnv::PlaceObjectsForCollection() {
  for (int i = 0; i < buttons_.buttons(); ++i) {
    button_states()[i] = rng().UniformDouble() < 0.5 ? 0 : 1;
  }
  // OGBench's initial target state (its env keeps the last episode's; ours starts afresh).
  target_states_.fill(0);
  target_button_ = 0;
}

void PuzzleEnv::SampleNewTarget(double /*p_stack: unused, as upstream*/, ManipInfo* /*info*/) {
  const int n = buttons_.buttons();
  target_button_ = std::min(n - 1, static_cast<int>(rng().UniformDouble() * n));
  target_states_[target_button_] = 1 - button_states()[target_button_];
}

void PuzzleEnv::PostStep() {
  const ButtonRule rule{buttons_.buttons(), layout().puzzle_rows, layout().puzzle_cols};
  ApplyButtonPresses(rule, buttons_.Q(prev_qpos()), buttons_.Q(data()->qpos), button_states());
}

void PuzzleEnv::WriteObjectObs(float* obs) const {
  buttons_.WriteObs(data(), button_states(), obs);
}

void PuzzleEnv::FillObjectInfo(ManipInfo* info) const {
  info->cubes = 0;
  buttons_.FillInfo(data(), button_states(), info);
  info->target = ManipTarget::kButton;
  info->target_button = target_button_;
  info->target_button_state = static_cast<int>(target_states_[target_button_]);
  info->target_button_top = buttons_.Top(data(), target_button_);
}

}  // namespace dfc::actor
