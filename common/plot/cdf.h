// EmpiricalCdf: a sample's empirical distribution function as the corner points of its step
// function, ready for Figure::Line. A handful of return samples (a critic's 16 quantiles) says
// more as a CDF than as a histogram: every sample shows, as one step of 1/n, and distributions
// of different sizes (16 quantiles, 1000 Monte Carlo returns) share one axis.
//
// Thread-safety: a pure function.
#pragma once

#include <vector>

namespace dfc::plot {

struct StepCurve {
  std::vector<double> xs;
  std::vector<double> ys;
};

// F(x) = (number of finite samples <= x) / n, from x_lo to x_hi: starts at (x_lo, 0), rises by
// 1/n at each sorted sample (a vertical segment; tied samples make one taller step) and ends at
// (x_hi, 1). Samples outside [x_lo, x_hi] still count; the curve is clamped to the range. No
// finite sample: an empty curve. x_lo <= x_hi (a DFC_CHECK).
StepCurve EmpiricalCdf(std::vector<double> samples, double x_lo, double x_hi);

}  // namespace dfc::plot
