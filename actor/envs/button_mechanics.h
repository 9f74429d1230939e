// The buttons' latched states (OGBench's scene and puzzle, docs/tasks.md, "The manipulation
// objects"): a press registers in the env step in which the button's slide joint crosses -0.02
// downwards (before the step above, after it at or below), once per crossing; a shallow push
// that stays above -0.02 registers nothing. In the scene a press toggles its own button; in the
// puzzle it toggles the button and its four grid neighbours (tasks::ToggleLightsOut).
//
// Thread-safety: pure functions over caller-owned arrays.
#pragma once

#include <cstdint>

namespace dfc::actor {

inline constexpr double kButtonPressQ = -0.02;

// Whether a step that took the joint from prev_q to q pressed the button.
inline bool ButtonPressed(double prev_q, double q) {
  return prev_q > kButtonPressQ && q <= kButtonPressQ;
}

// Which buttons a press toggles. rows = cols = 0: only the pressed one (the scene's two);
// otherwise the lights-out rule on a rows x cols grid (buttons = rows * cols).
struct ButtonRule {
  int buttons = 0;
  int rows = 0;
  int cols = 0;
};

// Applies the presses of one env step to `states` (rule.buttons values 0 / 1): button i is
// pressed when ButtonPressed(prev_q[i], q[i]); the presses are applied in index order (they
// commute). prev_q is the joints' position before the step, q after it. Returns the number of
// presses. Allocates nothing.
int ApplyButtonPresses(const ButtonRule& rule, const double* prev_q, const double* q,
                       std::int64_t* states);

}  // namespace dfc::actor
