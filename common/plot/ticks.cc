#include "common/plot/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/check.h"

namespace dfc::plot {

double NiceStep(double span, int target_count) {
  DFC_CHECK(std::isfinite(span) && span > 0 && target_count >= 1)
      << "span " << span << ", target_count " << target_count;
  const double raw = span / target_count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  // The 1e-9 slack keeps a raw step of exactly 2 x 10^k (seen as 1.9999999999) at 2, not 5.
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * magnitude >= raw * (1 - 1e-9)) return m * magnitude;
  }
  return 10 * magnitude;
}

std::vector<double> NiceTicks(double lo, double hi, int target_count) {
  DFC_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo < hi) << "range " << lo << ".." << hi;
  const double step = NiceStep(hi - lo, target_count);
  // Ticks as integer multiples of the step, so no error accumulates from tick to tick.
  const double first = std::ceil(lo / step - 1e-6);
  const double last = std::floor(hi / step + 1e-6);
  std::vector<double> ticks;
  for (double k = first; k <= last; ++k) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::string FormatTick(double value, double step) {
  DFC_CHECK(std::isfinite(step) && step > 0) << "tick step " << step;
  // Rounding noise around zero (and -0) prints as plain zero, never "-0.0".
  if (std::abs(value) < step * 1e-6) value = 0.0;
  // Decimal places of the step's leading digit: 0.2 -> 1, 0.05 -> 2, 5 -> 0.
  const int step_exponent = static_cast<int>(std::floor(std::log10(step) + 1e-6));
  char buf[64];
  if (step < 1e-4 || step >= 1e6) {
    if (value == 0.0) return "0";
    const int value_exponent = static_cast<int>(std::floor(std::log10(std::abs(value)) + 1e-9));
    const int digits = std::max(0, value_exponent - step_exponent);
    std::snprintf(buf, sizeof(buf), "%.*e", std::min(digits, 15), value);
  } else {
    std::snprintf(buf, sizeof(buf), "%.*f", std::max(0, -step_exponent), value);
  }
  return buf;
}

}  // namespace dfc::plot
