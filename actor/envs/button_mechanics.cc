#include "actor/envs/button_mechanics.h"

#include "common/check.h"
#include "common/tasks/lights_out.h"

namespace dfc::actor {

int ApplyButtonPresses(const ButtonRule& rule, const double* prev_q, const double* q,
                       std::int64_t* states) {
  DFC_CHECK(rule.rows == 0 || rule.rows * rule.cols == rule.buttons)
      << rule.rows << "x" << rule.cols << " grid for " << rule.buttons << " buttons";
  int presses = 0;
  for (int i = 0; i < rule.buttons; ++i) {
    if (!ButtonPressed(prev_q[i], q[i])) continue;
    ++presses;
    if (rule.rows == 0) {
      states[i] = 1 - states[i];
    } else {
      tasks::ToggleLightsOut(rule.rows, rule.cols, i, states);
    }
  }
  return presses;
}

}  // namespace dfc::actor
