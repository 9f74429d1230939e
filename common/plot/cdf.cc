#include "common/plot/cdf.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"

namespace dfc::plot {

StepCurve EmpiricalCdf(std::vector<double> samples, double x_lo, double x_hi) {
  DFC_CHECK(std::isfinite(x_lo) && std::isfinite(x_hi) && x_lo <= x_hi)
      << "CDF range " << x_lo << ".." << x_hi;
  std::erase_if(samples, [](double v) { return !std::isfinite(v); });
  StepCurve c;
  if (samples.empty()) return c;
  std::sort(samples.begin(), samples.end());
  const double n = static_cast<double>(samples.size());
  c.xs.push_back(x_lo);
  c.ys.push_back(0.0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    // Ties: one step, up to the last of the equal samples.
    if (i + 1 < samples.size() && samples[i + 1] == samples[i]) continue;
    const double x = std::clamp(samples[i], x_lo, x_hi);
    c.xs.push_back(x);
    c.ys.push_back(c.ys.back());
    c.xs.push_back(x);
    c.ys.push_back(static_cast<double>(i + 1) / n);
  }
  c.xs.push_back(x_hi);
  c.ys.push_back(1.0);
  return c;
}

}  // namespace dfc::plot
