// The lights-out rule of OGBench's puzzle tasks and its solver (docs/tasks.md, "The puzzle
// rule"): on a rows x cols grid of 0 / 1 buttons (index r * cols + c), a press toggles the button
// and its four grid neighbours that exist. Presses commute and pressing twice undoes, so which
// buttons to press to take one state to another is a linear system over GF(2).
//
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace dfc::tasks {

// Applies one press of button `index` to `states` (rows * cols values, each 0 or 1).
void ToggleLightsOut(int rows, int cols, int index, std::int64_t* states);

// The buttons to press (each once, ascending; any order gives the same result) that take `init`
// to `goal`, the fewest among all solutions; nullopt if none exists (on 4 x 4 the rule's matrix
// has rank 12, so some states are unreachable). init and goal hold rows * cols values.
std::optional<std::vector<int>> SolveLightsOut(int rows, int cols,
                                               const std::vector<std::int64_t>& init,
                                               const std::vector<std::int64_t>& goal);

}  // namespace dfc::tasks
