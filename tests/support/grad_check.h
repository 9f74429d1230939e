// Finite-difference gradient checks in double precision.
//
// CheckGradient perturbs each entry of `x` by +-h, evaluates `loss` (central difference), and
// compares with `analytic`. The error of an entry is |analytic - numeric| / max(|analytic|,
// |numeric|, floor): relative for gradients of normal size, absolute (scaled by 1/floor) for tiny
// ones, so a gradient that should be 0 must be within floor * tolerance of 0.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <span>

namespace dfc::testing {

struct GradCheckResult {
  double max_error = 0.0;
  std::size_t worst_index = 0;
  double analytic = 0.0;
  double numeric = 0.0;
};

inline GradCheckResult CheckGradient(std::span<double> x, std::span<const double> analytic,
                                     const std::function<double()>& loss, double h = 1e-5,
                                     double floor = 1e-4) {
  GradCheckResult result;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double saved = x[i];
    x[i] = saved + h;
    const double up = loss();
    x[i] = saved - h;
    const double down = loss();
    x[i] = saved;
    const double numeric = (up - down) / (2 * h);
    const double scale = std::max({std::abs(analytic[i]), std::abs(numeric), floor});
    const double error = std::abs(analytic[i] - numeric) / scale;
    if (error > result.max_error) result = {error, i, analytic[i], numeric};
  }
  return result;
}

}  // namespace dfc::testing
