#include "actor/maze_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

#include "common/check.h"
#include "common/plot/canvas.h"
#include "common/plot/text.h"

namespace dfc::actor {
namespace {

using plot::Canvas;
using plot::DataTransform;
using plot::Point;

constexpr double kHalfCell = tasks::kMazeUnit / 2;
constexpr int kAutoMazeSidePx = 640;

// Pixels per world unit of the figure's (equal-aspect) transform.
double PixelsPerUnit(const DataTransform& t) { return t.PixelX(1.0) - t.PixelX(0.0); }

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// The legend labels MakeMazeFigure lists, in order.
std::vector<std::string> LegendLabels(const MazeSpec& spec) {
  std::vector<std::string> labels = {"start", "goal"};
  if (spec.risky) {
    labels.push_back("risky (p=" + Number(spec.risky->probability) + ", -" +
                     Number(spec.risky->penalty) + ")");
  }
  if (spec.teleporters) {
    labels.push_back("teleport in");
    labels.push_back("teleport exit");
  }
  return labels;
}

// Width of the strip right of the maze that holds the legend: Figure's legend box (8 px padding,
// a 24 px swatch, a 6 px gap, the widest label, 8 px padding) plus its 8 px inset on both sides.
int LegendStripPx(const std::vector<std::string>& labels, double font_size) {
  double widest = 0;
  for (const std::string& label : labels) {
    widest = std::max(widest, plot::TextWidth(label, font_size));
  }
  return static_cast<int>(std::ceil(8 + 24 + 6 + widest + 8 + 2 * 8));
}

}  // namespace

plot::Figure MakeMazeFigure(const MazeSpec& spec, const MazeFigureOptions& options) {
  DFC_CHECK(spec.map != nullptr) << "MakeMazeFigure: the spec of " << spec.env_name
                                 << " has no map";
  const MazeGrid grid(*spec.map);
  const int longer = std::max(grid.rows(), grid.cols());
  // Canvas::kMaxSide bounds the canvas; leave room for the margins and the legend strip.
  const int max_cell = std::max(1, (plot::Canvas::kMaxSide - 1024) / longer);
  const int cell_px = std::clamp(options.cell_px > 0 ? options.cell_px : kAutoMazeSidePx / longer,
                                 8, std::max(8, max_cell));

  plot::FigureOptions fo;
  fo.grid = false;  // the walls are the reference; grid lines would only cross the free cells
  fo.equal_aspect = true;
  fo.legend = options.legend ? plot::LegendPosition::kTopRight : plot::LegendPosition::kNone;
  const int strip_px = options.legend ? LegendStripPx(LegendLabels(spec), fo.font_size) : 0;
  // Set ranges are used as given, so the plot area itself carries the equal aspect: cell_px
  // pixels per cell along both axes, plus the legend strip in x.
  const int area_w = grid.cols() * cell_px + strip_px;
  const int area_h = grid.rows() * cell_px;
  fo.width = static_cast<int>(fo.margin_left + fo.margin_right) + area_w;
  fo.height = static_cast<int>(fo.margin_top + fo.margin_bottom) + area_h;

  plot::Figure figure(fo);
  figure.SetTitle(options.title.empty() ? spec.env_name : options.title);
  figure.SetXLabel("x");
  figure.SetYLabel("y");
  const double x_lo = -tasks::kMazeUnit - kHalfCell;
  const double y_lo = -tasks::kMazeUnit - kHalfCell;
  const double unit_px = cell_px / tasks::kMazeUnit;
  figure.SetXRange(x_lo, x_lo + area_w / unit_px);
  figure.SetYRange(y_lo, y_lo + area_h / unit_px);

  for (int i = 0; i < grid.rows(); ++i) {
    for (int j = 0; j < grid.cols(); ++j) {
      if (grid.Free({i, j})) continue;
      const auto [x, y] = grid.Center({i, j});
      figure.Rect(x - kHalfCell, y - kHalfCell, x + kHalfCell, y + kHalfCell, kMazeWallColor);
    }
  }

  // Special cells under the start and goal markers.
  if (spec.risky) {
    for (const Cell c : spec.risky->cells) {
      const auto [x, y] = grid.Center(c);
      figure.Rect(x - kHalfCell, y - kHalfCell, x + kHalfCell, y + kHalfCell, kMazeRiskyColor,
                  /*alpha=*/0.3f);
    }
  }
  if (spec.teleporters) {
    const Teleporters tp = *spec.teleporters;
    figure.Custom([tp, grid](Canvas& canvas, const DataTransform& t) {
      const double scale = PixelsPerUnit(t);
      for (const Cell c : tp.inbound) {
        const auto [x, y] = grid.Center(c);
        canvas.FillCircle(t.ToPixel(x, y), tp.radius * scale, kMazeTeleportColor, 0.35f);
      }
      for (const Cell c : tp.outbound) {
        const auto [x, y] = grid.Center(c);
        canvas.FillCircle(t.ToPixel(x, y), /*radius=*/6, kMazeTeleportColor);
      }
    });
  }
  const auto goal = grid.Center(spec.goal);
  const double goal_radius = spec.success_threshold;
  figure.Custom([goal, goal_radius](Canvas& canvas, const DataTransform& t) {
    const Point p = t.ToPixel(goal[0], goal[1]);
    const double r = goal_radius * PixelsPerUnit(t);
    canvas.FillCircle(p, r, kMazeGoalColor, 0.6f);
    canvas.StrokeCircle(p, r, plot::kDarkGray, 1.5);
  });
  const auto start = grid.Center(spec.start);
  figure.Scatter({start[0]}, {start[1]}, plot::kBlack, "start", /*radius=*/5);

  // Legend-only entries (no points) for what Custom and Rect drew, in LegendLabels' order.
  const std::vector<std::string> labels = LegendLabels(spec);
  std::size_t next = 1;
  figure.Scatter({}, {}, kMazeGoalColor, labels[next++], 5);
  if (spec.risky) figure.Scatter({}, {}, kMazeRiskyColor, labels[next++], 5, 0.4f);
  if (spec.teleporters) {
    figure.Scatter({}, {}, kMazeTeleportColor, labels[next++], 5, 0.35f);
    figure.Scatter({}, {}, kMazeTeleportColor, labels[next++], 5);
  }
  return figure;
}

float TrajectoryAlpha(const TrajectoryStyle& style, int count) {
  if (style.alpha > 0) return std::min(style.alpha, 1.0f);
  if (count <= kOpaqueTrajectories) return 1.0f;
  return std::max(0.15f, static_cast<float>(kOpaqueTrajectories) / static_cast<float>(count));
}

void AddTrajectories(plot::Figure& figure, const std::vector<XyPath>& paths,
                     const TrajectoryStyle& style) {
  for (const XyPath& p : paths) DFC_CHECK(p.xs.size() == p.ys.size());
  const float alpha = TrajectoryAlpha(style, static_cast<int>(paths.size()));
  // End dots stay visible a little longer than the lines as the paths fade.
  const float end_alpha = std::min(1.0f, 2 * alpha);
  figure.Custom([paths, style, alpha, end_alpha](Canvas& canvas, const DataTransform& t) {
    for (std::size_t k = 0; k < paths.size(); ++k) {
      const plot::Rgb color = plot::PaletteColor(static_cast<int>(k));
      const XyPath& path = paths[k];
      std::vector<Point> run;
      std::optional<Point> end;
      auto flush = [&] {
        if (run.size() >= 2) canvas.Polyline(std::move(run), color, style.width, alpha);
        run.clear();
      };
      std::optional<std::size_t> last;  // index of the previous finite point in this run
      for (std::size_t i = 0; i < path.xs.size(); ++i) {
        if (!std::isfinite(path.xs[i]) || !std::isfinite(path.ys[i])) {
          flush();
          last.reset();
          continue;
        }
        const Point p = t.ToPixel(path.xs[i], path.ys[i]);
        if (last && std::hypot(path.xs[i] - path.xs[*last], path.ys[i] - path.ys[*last]) >
                        style.jump_length) {
          flush();
          canvas.Segment(*end, p, color, 1.0, 0.6f * alpha, /*dash=*/4.0);
        }
        run.push_back(p);
        end = p;
        last = i;
      }
      flush();
      if (end) {
        canvas.FillCircle(*end, style.end_radius, color, end_alpha);
        canvas.StrokeCircle(*end, style.end_radius, plot::kDarkGray, 1.0, end_alpha);
      }
    }
  });
}

}  // namespace dfc::actor
