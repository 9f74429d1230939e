// The steady clock the roles time their loops with (status intervals, silence, waiting).
// Stateless; safe from any thread.
#pragma once

#include <chrono>

namespace dfc {

// Seconds from `t` to now on the steady clock (never negative: the clock does not go back).
inline double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace dfc
