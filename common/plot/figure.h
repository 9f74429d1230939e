// Figure: axes on a Canvas, for learning curves, return distributions (CDFs, cdf.h) and maze
// trajectories. It owns the series added to it (lines, scatters, histograms, data-space
// rectangles, vertical markers, custom drawing callbacks) and the axis settings, and renders them
// into a fresh Canvas: grid, data clipped to the plot area, frame, ticks with nice numbers (1, 2, 5
// x 10^k), axis labels, title and legend.
//
// Call order: construct with FigureOptions, add series and settings in any order, then Render()
// (or Save(path)) as often as wanted. Ranges are either set (SetXRange / SetYRange) or derived
// from all the data when rendering (padded by options.padding on both sides; the y range of a
// histogram starts at 0), so Transform() -- the data->pixel map -- is final only once every series
// is in. Data coordinates have y up; pixels have y down.
//
// Non-finite data (NaN in a learning curve) never reaches the canvas: a line breaks at a
// non-finite point, and scatters and histograms skip such values.
//
// Thread-safety: none while adding; concurrent const calls are fine.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/plot/canvas.h"
#include "common/plot/color.h"
#include "common/status.h"

namespace dfc::plot {

// Maps a data-space box [x_lo, x_hi] x [y_lo, y_hi] onto a pixel rectangle: x_lo to the left edge,
// x_hi to the right, y_lo to the bottom, y_hi to the top.
class DataTransform {
 public:
  // x_lo < x_hi and y_lo < y_hi, finite (a DFC_CHECK).
  DataTransform(const PixelRect& area, double x_lo, double x_hi, double y_lo, double y_hi);

  double PixelX(double x) const;
  double PixelY(double y) const;
  Point ToPixel(double x, double y) const { return {PixelX(x), PixelY(y)}; }
  // The pixel rectangle of the data box with corners (x0, y0) and (x1, y1), given in any order.
  PixelRect ToPixelRect(double x0, double y0, double x1, double y1) const;

  const PixelRect& area() const { return area_; }
  double x_lo() const { return x_lo_; }
  double x_hi() const { return x_hi_; }
  double y_lo() const { return y_lo_; }
  double y_hi() const { return y_hi_; }

 private:
  PixelRect area_;
  double x_lo_, x_hi_, y_lo_, y_hi_;
};

// kBest: the inside corner of the plot area with the least data under the legend (ties go in the
// order top-right, top-left, bottom-right, bottom-left).
enum class LegendPosition { kBest, kTopRight, kTopLeft, kBottomRight, kBottomLeft, kNone };

struct FigureOptions {
  int width = 800;  // canvas size in px
  int height = 500;
  // Room between the canvas edge and the plot area for tick labels, axis labels and the title.
  double margin_left = 76;
  double margin_right = 24;
  double margin_top = 40;
  double margin_bottom = 56;
  double font_size = 12;   // tick labels, legend, marker labels (px)
  double label_size = 13;  // axis labels
  double title_size = 16;
  double padding = 0.05;  // auto ranges extend by this fraction of the data span on each side
  int target_ticks = 6;   // at most this many + 1 ticks per axis
  bool grid = true;
  // One data unit as long in x as in y: ranges widen around their centre to make it so (maps).
  bool equal_aspect = false;
  LegendPosition legend = LegendPosition::kBest;
};

// Counts of the finite `values` in `bins` equal bins over [lo, hi]; a value equal to hi falls in
// the last bin, values outside [lo, hi] are not counted. bins >= 1 and lo < hi (a DFC_CHECK).
std::vector<std::int64_t> BinCounts(const std::vector<double>& values, int bins, double lo,
                                    double hi);

class Figure {
 public:
  // Draws on the canvas (clipped to the plot area) with the figure's final transform.
  using DrawFn = std::function<void(Canvas&, const DataTransform&)>;

  // The plot area must keep at least 1x1 px inside the margins (a DFC_CHECK).
  explicit Figure(FigureOptions options = {});

  void SetTitle(std::string title) { title_ = std::move(title); }
  void SetXLabel(std::string label) { x_label_ = std::move(label); }
  void SetYLabel(std::string label) { y_label_ = std::move(label); }
  // lo < hi, finite (a DFC_CHECK). A set range is used as given: no padding, no equal aspect.
  void SetXRange(double lo, double hi);
  void SetYRange(double lo, double hi);

  // Series. xs and ys have equal lengths (a DFC_CHECK); an empty label keeps the series out of
  // the legend. Later series paint over earlier ones.
  void Line(const std::vector<double>& xs, const std::vector<double>& ys, Rgb color,
            std::string label = "", double width = 2.0);
  void Scatter(const std::vector<double>& xs, const std::vector<double>& ys, Rgb color,
               std::string label = "", double radius = 3.0, float alpha = 1.0f);
  // `bins` equal bins (>= 1) over the finite values' own range, drawn as bars of the counts;
  // translucent by default so that several distributions can overlap.
  void Histogram(const std::vector<double>& values, int bins, Rgb color, std::string label = "",
                 float alpha = 0.6f);
  // A filled data-space rectangle (a maze wall); counts towards the auto ranges.
  void Rect(double x0, double y0, double x1, double y1, Rgb color, float alpha = 1.0f);
  // A dashed vertical line across the plot at data x, with `label` beside its top (e.g. the
  // offline -> online switch). Counts towards the x auto range.
  void VerticalMarker(double x, std::string label, Rgb color = kDarkGray);
  // Custom drawing in data space; does not count towards the auto ranges.
  void Custom(DrawFn draw);

  // The ranges, plot area and transform Render uses, given the series added so far.
  PixelRect PlotArea() const;
  DataTransform Transform() const;

  Canvas Render() const;
  // SaveFigure(Render(), path).
  Status Save(const std::string& path) const;

 private:
  enum class Kind { kLine, kScatter, kBars, kRect, kMarker, kCustom };
  struct Series {
    // Every member has an initializer, so designated initializers may name only what they set.
    Kind kind = Kind::kLine;
    std::vector<double> xs{};  // line / scatter points; bars: left edges; rect: x0, x1; marker: x
    std::vector<double> ys{};  // line / scatter points; bars: counts; rect: y0, y1
    double bar_width = 0.0;    // bars only: bin width in data units
    Rgb color{};
    std::string label{};
    double size = 0.0;  // line width or scatter radius, px
    float alpha = 1.0f;
    DrawFn draw{};  // kCustom only
  };
  struct Extent {
    double lo, hi;
  };

  // The data's extent along x (or y), over every series that counts towards auto ranges.
  std::optional<Extent> DataExtent(bool along_x) const;
  void DrawSeries(Canvas& canvas, const DataTransform& t, const Series& s) const;
  void DrawAxes(Canvas& canvas, const DataTransform& t) const;
  void DrawLegend(Canvas& canvas, const DataTransform& t) const;
  // How much data a legend at `box` would hide: segments and markers crossing it, points and
  // bars inside it.
  int Clutter(const PixelRect& box, const DataTransform& t) const;

  FigureOptions options_;
  std::string title_, x_label_, y_label_;
  std::optional<Extent> x_range_, y_range_;  // set by SetXRange / SetYRange
  std::vector<Series> series_;               // in painting order
};

// Writes `canvas` to `path` as PNG (.png), SVG (.svg) or PDF (.pdf), by the extension (any case),
// atomically (render.h draws them, all with cairo). Any other extension is an error naming the
// path and the accepted extensions.
Status SaveFigure(const Canvas& canvas, const std::string& path);

}  // namespace dfc::plot
