#include "deploy/cli/return_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/plot/cdf.h"
#include "common/plot/color.h"

namespace dfc::deploy {

plot::Figure ReturnCdfFigure(const ReturnCdfInputs& in) {
  double lo = INFINITY, hi = -INFINITY;
  for (const std::vector<double>* v : {&in.main, &in.flow, &in.truth, &in.huber}) {
    for (const double x : *v) {
      if (!std::isfinite(x)) continue;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  if (in.mean && std::isfinite(*in.mean)) {
    lo = std::min(lo, *in.mean);
    hi = std::max(hi, *in.mean);
  }
  if (!(lo <= hi)) {  // no sample at all: an empty unit axis
    lo = 0;
    hi = 1;
  }
  // A point mass still gets an axis of some width around it.
  const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(0.5, 0.1 * std::abs(lo));
  lo -= pad;
  hi += pad;

  plot::Figure f;
  f.SetTitle(in.title);
  f.SetXLabel(in.x_label);
  f.SetYLabel("P(return <= x)");
  // The range is set so that every CDF runs from the left edge (0) to the right edge (1).
  f.SetXRange(lo, hi);
  f.SetYRange(-0.03, 1.03);
  auto add = [&](const std::vector<double>& samples, plot::Rgb color, const std::string& label,
                 double width) {
    if (samples.empty()) return;
    const plot::StepCurve c = plot::EmpiricalCdf(samples, lo, hi);
    f.Line(c.xs, c.ys, color, label, width);
  };
  add(in.truth, plot::kBlack, in.truth_label, 3.0);
  add(in.huber, plot::kDarkGray, in.huber_label, 1.0);
  char label[64];
  std::snprintf(label, sizeof(label), "flow critic (%zu ODE samples)", in.flow.size());
  add(in.flow, plot::PaletteColor(1), label, 2.0);
  std::snprintf(label, sizeof(label), "main critic (%zu quantiles)", in.main.size());
  add(in.main, plot::PaletteColor(0), label, 2.0);
  if (in.mean && std::isfinite(*in.mean)) {
    std::snprintf(label, sizeof(label), "mean %.2f", *in.mean);
    f.VerticalMarker(*in.mean, label);
  }
  return f;
}

}  // namespace dfc::deploy
