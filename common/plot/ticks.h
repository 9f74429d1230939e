// Axis numbers: "nice" tick steps (1, 2 or 5 times a power of ten), the ticks they put inside a
// range, and tick labels with just as many decimals as the step needs, so an axis reads
// 0 0.2 0.4 ... and never 0.20000000000000001.
//
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <vector>

namespace dfc::plot {

// The smallest of {1, 2, 5} x 10^k that is at least span / target_count, so a range of `span`
// gets at most target_count + 1 ticks. span > 0 and target_count >= 1 (a DFC_CHECK).
double NiceStep(double span, int target_count);

// The multiples of NiceStep(hi - lo, target_count) in [lo, hi], ascending; ticks within a
// millionth of a step of an end count as inside. lo < hi, both finite (a DFC_CHECK).
std::vector<double> NiceTicks(double lo, double hi, int target_count = 6);

// `value` (a tick of a step-`step` axis) as text: fixed-point with the decimals the step needs
// ("0.4" for step 0.2, "15" for step 5), or scientific ("2e-05", "1.5e+07") when the step is below
// 1e-4 or from 1e6 up. Zero gets the same decimals as its neighbours ("0.0" beside "0.2") and
// never a minus sign.
std::string FormatTick(double value, double step);

}  // namespace dfc::plot
