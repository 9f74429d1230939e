#include "deploy/cli/curve_figures.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/plot/color.h"
#include "common/plot/tile.h"

namespace dfc::deploy {
namespace {

using plot::Canvas;
using plot::DataTransform;

constexpr int kPageColumns = 3;
constexpr float kBandAlpha = 0.2f;

bool Finite(double a, double b, double c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

// A filled band between lo and hi, linear between the points: one polygon per run of finite
// points with rising steps (hi forwards, then lo backwards), filled once so a translucent band
// stays even. A lone point (no finite neighbour) gets a short bar instead.
void DrawBand(Canvas& canvas, const DataTransform& t, const std::vector<double>& xs,
              const std::vector<double>& lo, const std::vector<double>& hi, plot::Rgb color) {
  const std::size_t n = xs.size();
  std::size_t i = 0;
  while (i < n) {
    if (!Finite(xs[i], lo[i], hi[i])) {
      ++i;
      continue;
    }
    std::size_t end = i + 1;  // the run is [i, end)
    while (end < n && Finite(xs[end], lo[end], hi[end]) && xs[end] > xs[end - 1]) ++end;
    if (end - i == 1) {
      const double top = t.PixelY(hi[i]), bottom = t.PixelY(lo[i]);
      canvas.FillRect({t.PixelX(xs[i]) - 3, top, 6, bottom - top}, color, kBandAlpha);
    } else {
      std::vector<plot::Point> outline;
      for (std::size_t k = i; k < end; ++k) outline.push_back(t.ToPixel(xs[k], hi[k]));
      for (std::size_t k = end; k-- > i;) outline.push_back(t.ToPixel(xs[k], lo[k]));
      canvas.FillPolygon(std::move(outline), color, kBandAlpha);
    }
    i = end;
  }
}

struct Extent {
  double lo = INFINITY;
  double hi = -INFINITY;
  void Take(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// A flag (`online`, 0 or 1 per row) says nothing as a curve: its panel would be a step between
// two values. A column counts as one when it has finite values and every one is 0 or 1.
bool IsFlag(const std::vector<double>& values) {
  return std::any_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); }) &&
         std::all_of(values.begin(), values.end(),
                     [](double v) { return !std::isfinite(v) || v == 0.0 || v == 1.0; });
}

}  // namespace

StatusOr<plot::Figure> EvalCurveFigure(const logging::CsvTable& log, const std::string& column,
                                       const std::string& std_column, const CurveOptions& options) {
  DFC_ASSIGN_OR_RETURN(auto steps, log.Require("step"));
  DFC_ASSIGN_OR_RETURN(auto values, log.Require(column));
  const std::vector<double>& xs = *steps;
  const std::vector<double>& ys = *values;
  const std::vector<double>* stds = std_column.empty() ? nullptr : log.Find(std_column);

  plot::Figure figure;
  figure.SetTitle(options.title);
  figure.SetXLabel("step");
  figure.SetYLabel(options.y_label);
  const plot::Rgb color = plot::PaletteColor(0);
  Extent y;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (std::isfinite(xs[i])) y.Take(ys[i]);
  }
  if (stds != nullptr) {
    std::vector<double> lo(xs.size()), hi(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i) {
      lo[i] = std::max(ys[i] - (*stds)[i], options.band_min);
      hi[i] = std::min(ys[i] + (*stds)[i], options.band_max);
      if (std::isfinite(xs[i])) {
        y.Take(lo[i]);
        y.Take(hi[i]);
      }
    }
    figure.Custom(
        [xs, lo = std::move(lo), hi = std::move(hi), color](
            Canvas& canvas, const DataTransform& t) { DrawBand(canvas, t, xs, lo, hi, color); });
    // The band is custom drawing, outside the auto range: the y range is set to hold it.
    if (y.lo < y.hi) {
      const double pad = 0.05 * (y.hi - y.lo);
      figure.SetYRange(y.lo - pad, y.hi + pad);
    }
  }
  const std::string label = stds != nullptr ? column + " \u00b1 " + std_column : "";
  figure.Line(xs, ys, color, label);
  figure.Scatter(xs, ys, color, "", /*radius=*/3);
  if (options.online_start) {
    figure.VerticalMarker(static_cast<double>(*options.online_start), "online");
  }
  return figure;
}

StatusOr<MetricsPage> MakeMetricsPage(const logging::CsvTable& log,
                                      std::optional<std::int64_t> online_start) {
  DFC_ASSIGN_OR_RETURN(auto steps, log.Require("step"));
  std::vector<std::string> metrics;
  for (const std::string& c : log.columns) {
    if (c != "step" && c != "wall_s" && !IsFlag(*log.Find(c))) metrics.push_back(c);
  }
  if (metrics.empty()) {
    return Status::Error(log.path +
                         " has no metric columns besides step, wall_s and flags (columns of only "
                         "0 and 1, such as online)");
  }

  plot::FigureOptions small;
  small.width = 420;
  small.height = 280;
  small.margin_left = 64;
  small.margin_right = 16;
  small.margin_top = 32;
  small.margin_bottom = 46;
  small.title_size = 13;
  small.target_ticks = 5;
  small.legend = plot::LegendPosition::kNone;
  const int columns = std::min(kPageColumns, static_cast<int>(metrics.size()));
  const int fit = plot::MaxTilesPerPage(small.width, small.height, columns);
  const int left_out = std::max(0, static_cast<int>(metrics.size()) - fit);
  metrics.resize(metrics.size() - static_cast<std::size_t>(left_out));

  std::vector<Canvas> tiles;
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    plot::Figure f(small);
    f.SetTitle(metrics[k]);
    f.SetXLabel("step");
    f.Line(*steps, *log.Find(metrics[k]), plot::PaletteColor(static_cast<int>(k)));
    if (online_start) f.VerticalMarker(static_cast<double>(*online_start), "online");
    tiles.push_back(f.Render());
  }
  return MetricsPage{plot::TileCanvases(tiles, columns), static_cast<int>(metrics.size()),
                     left_out};
}

}  // namespace dfc::deploy
