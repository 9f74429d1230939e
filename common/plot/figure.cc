#include "common/plot/figure.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/check.h"
#include "common/plot/render.h"
#include "common/plot/text.h"
#include "common/plot/ticks.h"

namespace dfc::plot {
namespace {

// A one-pixel line drawn at a pixel centre covers one row or column fully instead of two halves.
double Crisp(double v) { return std::floor(v) + 0.5; }

// Baseline offset that centres text of `size_px` vertically on a point: half the cap height.
double HalfCap(double size_px) { return 0.35 * size_px; }

// Rectangles with edges on whole pixels: neighbouring bars (or maze walls) then share their edge
// pixels exactly instead of each half-covering them, which would leave a pale seam. An axis whose
// rounded size would be 0 stays exact, so a sliver of a bar still shows.
PixelRect SnapToPixels(const PixelRect& r) {
  PixelRect s = r;
  const double x0 = std::round(r.x), x1 = std::round(r.x + r.width);
  const double y0 = std::round(r.y), y1 = std::round(r.y + r.height);
  if (x1 > x0) s = {x0, s.y, x1 - x0, s.height};
  if (y1 > y0) s = {s.x, y0, s.width, y1 - y0};
  return s;
}

bool Inside(Point p, const PixelRect& r) {
  return p.x >= r.x && p.x <= r.x + r.width && p.y >= r.y && p.y <= r.y + r.height;
}

bool Overlaps(const PixelRect& a, const PixelRect& b) {
  return a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
}

// Whether segment ab passes through r: Liang-Barsky clipping of the parameter range [0, 1]
// against the four edges.
bool Crosses(Point a, Point b, const PixelRect& r) {
  double t0 = 0, t1 = 1;
  auto clip = [&](double p, double q) {
    if (p == 0) return q >= 0;  // parallel to this edge: inside or outside throughout
    const double t = q / p;
    if (p < 0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  const double dx = b.x - a.x, dy = b.y - a.y;
  return clip(-dx, a.x - r.x) && clip(dx, r.x + r.width - a.x) && clip(-dy, a.y - r.y) &&
         clip(dy, r.y + r.height - a.y);
}

constexpr double kTickLength = 5;
constexpr double kTickGap = 3;  // between a tick mark and its label
constexpr double kMarkerDash = 6;

}  // namespace

DataTransform::DataTransform(const PixelRect& area, double x_lo, double x_hi, double y_lo,
                             double y_hi)
    : area_(area), x_lo_(x_lo), x_hi_(x_hi), y_lo_(y_lo), y_hi_(y_hi) {
  DFC_CHECK(std::isfinite(x_hi - x_lo) && std::isfinite(y_hi - y_lo) && x_lo < x_hi && y_lo < y_hi)
      << "data ranges x " << x_lo << ".." << x_hi << ", y " << y_lo << ".." << y_hi;
}

double DataTransform::PixelX(double x) const {
  return area_.x + (x - x_lo_) / (x_hi_ - x_lo_) * area_.width;
}

double DataTransform::PixelY(double y) const {
  return area_.y + area_.height - (y - y_lo_) / (y_hi_ - y_lo_) * area_.height;
}

PixelRect DataTransform::ToPixelRect(double x0, double y0, double x1, double y1) const {
  const double left = PixelX(std::min(x0, x1)), right = PixelX(std::max(x0, x1));
  const double top = PixelY(std::max(y0, y1)), bottom = PixelY(std::min(y0, y1));
  return {left, top, right - left, bottom - top};
}

std::vector<std::int64_t> BinCounts(const std::vector<double>& values, int bins, double lo,
                                    double hi) {
  DFC_CHECK(bins >= 1 && std::isfinite(lo) && std::isfinite(hi) && lo < hi)
      << bins << " bins over " << lo << ".." << hi;
  std::vector<std::int64_t> counts(static_cast<std::size_t>(bins), 0);
  for (const double v : values) {
    if (!std::isfinite(v) || v < lo || v > hi) continue;
    const auto bin = static_cast<int>(std::floor((v - lo) / (hi - lo) * bins));
    ++counts[static_cast<std::size_t>(std::min(bin, bins - 1))];
  }
  return counts;
}

Figure::Figure(FigureOptions options) : options_(std::move(options)) {
  const PixelRect area = PlotArea();
  DFC_CHECK(area.width >= 1 && area.height >= 1)
      << "margins leave no plot area in a " << options_.width << "x" << options_.height
      << " figure";
  DFC_CHECK(options_.target_ticks >= 1 && options_.padding >= 0) << "bad figure options";
}

void Figure::SetXRange(double lo, double hi) {
  DFC_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo < hi) << "x range " << lo << ".." << hi;
  x_range_ = Extent{lo, hi};
}

void Figure::SetYRange(double lo, double hi) {
  DFC_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo < hi) << "y range " << lo << ".." << hi;
  y_range_ = Extent{lo, hi};
}

void Figure::Line(const std::vector<double>& xs, const std::vector<double>& ys, Rgb color,
                  std::string label, double width) {
  DFC_CHECK(xs.size() == ys.size()) << xs.size() << " xs but " << ys.size() << " ys";
  DFC_CHECK(std::isfinite(width) && width > 0) << "line width " << width;
  series_.push_back({.kind = Kind::kLine,
                     .xs = xs,
                     .ys = ys,
                     .color = color,
                     .label = std::move(label),
                     .size = width});
}

void Figure::Scatter(const std::vector<double>& xs, const std::vector<double>& ys, Rgb color,
                     std::string label, double radius, float alpha) {
  DFC_CHECK(xs.size() == ys.size()) << xs.size() << " xs but " << ys.size() << " ys";
  DFC_CHECK(std::isfinite(radius) && radius > 0 && alpha >= 0 && alpha <= 1) << "scatter style";
  series_.push_back({.kind = Kind::kScatter,
                     .xs = xs,
                     .ys = ys,
                     .color = color,
                     .label = std::move(label),
                     .size = radius,
                     .alpha = alpha});
}

void Figure::Histogram(const std::vector<double>& values, int bins, Rgb color, std::string label,
                       float alpha) {
  DFC_CHECK(bins >= 1 && alpha >= 0 && alpha <= 1) << bins << " bins, alpha " << alpha;
  Series s{.kind = Kind::kBars, .color = color, .label = std::move(label), .alpha = alpha};
  double lo = INFINITY, hi = -INFINITY;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // No finite values: no bars, but the legend still names the series.
  if (lo <= hi) {
    // All values equal: one unit-wide span around them, so the bars have a width.
    if (lo == hi) {
      lo -= 0.5;
      hi += 0.5;
    }
    const std::vector<std::int64_t> counts = BinCounts(values, bins, lo, hi);
    s.bar_width = (hi - lo) / bins;
    for (int i = 0; i < bins; ++i) {
      s.xs.push_back(lo + i * s.bar_width);
      s.ys.push_back(static_cast<double>(counts[static_cast<std::size_t>(i)]));
    }
  }
  series_.push_back(std::move(s));
}

void Figure::Rect(double x0, double y0, double x1, double y1, Rgb color, float alpha) {
  DFC_CHECK(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1) &&
            alpha >= 0 && alpha <= 1)
      << "data rectangle";
  series_.push_back({.kind = Kind::kRect,
                     .xs = {std::min(x0, x1), std::max(x0, x1)},
                     .ys = {std::min(y0, y1), std::max(y0, y1)},
                     .color = color,
                     .alpha = alpha});
}

void Figure::VerticalMarker(double x, std::string label, Rgb color) {
  DFC_CHECK(std::isfinite(x)) << "marker at " << x;
  series_.push_back({.kind = Kind::kMarker, .xs = {x}, .color = color, .label = std::move(label)});
}

void Figure::Custom(DrawFn draw) {
  DFC_CHECK(draw != nullptr) << "empty custom drawing";
  series_.push_back({.kind = Kind::kCustom, .draw = std::move(draw)});
}

PixelRect Figure::PlotArea() const {
  return {options_.margin_left, options_.margin_top,
          options_.width - options_.margin_left - options_.margin_right,
          options_.height - options_.margin_top - options_.margin_bottom};
}

std::optional<Figure::Extent> Figure::DataExtent(bool along_x) const {
  double lo = INFINITY, hi = -INFINITY;
  auto take = [&](double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const Series& s : series_) {
    switch (s.kind) {
      case Kind::kLine:
      case Kind::kScatter:
        // Only whole points count: a NaN y must not stretch the x range to its x.
        for (std::size_t i = 0; i < s.xs.size(); ++i) {
          if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i])) take(along_x ? s.xs[i] : s.ys[i]);
        }
        break;
      case Kind::kBars:
        if (s.xs.empty()) break;
        if (along_x) {
          take(s.xs.front());
          take(s.xs.back() + s.bar_width);
        } else {
          take(0.0);
          for (const double c : s.ys) take(c);
        }
        break;
      case Kind::kRect:
        take(along_x ? s.xs[0] : s.ys[0]);
        take(along_x ? s.xs[1] : s.ys[1]);
        break;
      case Kind::kMarker:
        if (along_x) take(s.xs[0]);
        break;
      case Kind::kCustom:
        break;
    }
  }
  if (lo > hi) return std::nullopt;
  return Extent{lo, hi};
}

DataTransform Figure::Transform() const {
  const PixelRect area = PlotArea();
  const bool has_bars = std::any_of(series_.begin(), series_.end(),
                                    [](const Series& s) { return s.kind == Kind::kBars; });
  auto auto_range = [&](std::optional<Extent> e, bool sticky_zero) {
    if (!e) return Extent{0.0, 1.0};
    if (e->lo == e->hi) {
      const double d = e->lo != 0 ? std::abs(e->lo) * 0.1 : 0.5;
      return Extent{e->lo - d, e->hi + d};
    }
    // Bars stand on zero: padding below them would float them above the axis.
    const double pad = options_.padding * (e->hi - e->lo);
    return Extent{sticky_zero && e->lo == 0 ? 0.0 : e->lo - pad, e->hi + pad};
  };
  Extent x = x_range_ ? *x_range_ : auto_range(DataExtent(/*along_x=*/true), false);
  Extent y = y_range_ ? *y_range_ : auto_range(DataExtent(/*along_x=*/false), has_bars);

  if (options_.equal_aspect) {
    // Widen the auto range(s) so both axes have the larger of the two data units per pixel.
    const double unit = std::max((x.hi - x.lo) / area.width, (y.hi - y.lo) / area.height);
    auto widen = [](Extent& e, double span) {
      const double mid = 0.5 * (e.lo + e.hi);
      e = {mid - 0.5 * span, mid + 0.5 * span};
    };
    if (!x_range_) widen(x, unit * area.width);
    if (!y_range_) widen(y, unit * area.height);
  }
  return DataTransform(area, x.lo, x.hi, y.lo, y.hi);
}

void Figure::DrawSeries(Canvas& canvas, const DataTransform& t, const Series& s) const {
  switch (s.kind) {
    case Kind::kLine: {
      // Runs of finite points; a lone point between gaps shows as a dot of the line's width.
      std::vector<Point> run;
      auto flush = [&] {
        if (run.size() == 1) canvas.FillCircle(run[0], s.size / 2, s.color);
        if (run.size() >= 2) canvas.Polyline(std::move(run), s.color, s.size);
        run.clear();
      };
      for (std::size_t i = 0; i < s.xs.size(); ++i) {
        if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i])) {
          run.push_back(t.ToPixel(s.xs[i], s.ys[i]));
        } else {
          flush();
        }
      }
      flush();
      break;
    }
    case Kind::kScatter:
      for (std::size_t i = 0; i < s.xs.size(); ++i) {
        if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i])) {
          canvas.FillCircle(t.ToPixel(s.xs[i], s.ys[i]), s.size, s.color, s.alpha);
        }
      }
      break;
    case Kind::kBars:
      for (std::size_t i = 0; i < s.xs.size(); ++i) {
        if (s.ys[i] > 0) {
          canvas.FillRect(SnapToPixels(t.ToPixelRect(s.xs[i], 0.0, s.xs[i] + s.bar_width, s.ys[i])),
                          s.color, s.alpha);
        }
      }
      break;
    case Kind::kRect:
      canvas.FillRect(SnapToPixels(t.ToPixelRect(s.xs[0], s.ys[0], s.xs[1], s.ys[1])), s.color,
                      s.alpha);
      break;
    case Kind::kMarker: {
      const PixelRect& a = t.area();
      const double x = Crisp(t.PixelX(s.xs[0]));
      canvas.Segment({x, a.y}, {x, a.y + a.height}, s.color, /*width=*/1.5, /*alpha=*/1.0f,
                     kMarkerDash);
      // The label goes right of the line, or left of it near the right edge so it stays inside.
      const bool flip = x > a.x + 0.75 * a.width;
      canvas.Text({flip ? x - 4 : x + 4, a.y + options_.font_size + 4}, s.label, options_.font_size,
                  flip ? Anchor::kEnd : Anchor::kStart, s.color);
      break;
    }
    case Kind::kCustom:
      s.draw(canvas, t);
      break;
  }
}

void Figure::DrawAxes(Canvas& canvas, const DataTransform& t) const {
  const PixelRect& a = t.area();
  const double fs = options_.font_size;
  const double left = Crisp(a.x), top = Crisp(a.y);
  const double right = Crisp(a.x + a.width) - 1, bottom = Crisp(a.y + a.height) - 1;
  canvas.Polyline({{left, top}, {right, top}, {right, bottom}, {left, bottom}, {left, top}},
                  kDarkGray, 1.0);

  // x ticks below the frame, labels centred under them.
  const double x_step = NiceStep(t.x_hi() - t.x_lo(), options_.target_ticks);
  for (const double v : NiceTicks(t.x_lo(), t.x_hi(), options_.target_ticks)) {
    const double x = Crisp(t.PixelX(v));
    canvas.Segment({x, bottom}, {x, bottom + kTickLength}, kDarkGray, 1.0);
    canvas.Text({x, bottom + kTickLength + kTickGap + 2 * HalfCap(fs)}, FormatTick(v, x_step), fs,
                Anchor::kMiddle);
  }
  // y ticks left of the frame, labels right-aligned against them.
  const double y_step = NiceStep(t.y_hi() - t.y_lo(), options_.target_ticks);
  double widest = 0;
  for (const double v : NiceTicks(t.y_lo(), t.y_hi(), options_.target_ticks)) {
    const double y = Crisp(t.PixelY(v));
    const std::string text = FormatTick(v, y_step);
    canvas.Segment({left - kTickLength, y}, {left, y}, kDarkGray, 1.0);
    canvas.Text({left - kTickLength - kTickGap, y + HalfCap(fs)}, text, fs, Anchor::kEnd);
    widest = std::max(widest, TextWidth(text, fs));
  }

  const double ls = options_.label_size;
  const double mid_x = a.x + a.width / 2, mid_y = a.y + a.height / 2;
  if (!x_label_.empty()) {
    const double below_ticks = bottom + kTickLength + kTickGap + 2 * HalfCap(fs);
    canvas.Text({mid_x, below_ticks + 8 + 2 * HalfCap(ls)}, x_label_, ls, Anchor::kMiddle);
  }
  if (!y_label_.empty()) {
    // Vertical text lies left of its baseline; keep it clear of the tick labels and the edge.
    const double baseline =
        std::max(left - kTickLength - kTickGap - widest - 8, 2 * HalfCap(ls) + 2);
    canvas.Text({baseline, mid_y}, y_label_, ls, Anchor::kMiddle, kDarkGray, /*vertical=*/true);
  }
  if (!title_.empty()) {
    canvas.Text({mid_x, a.y / 2 + HalfCap(options_.title_size)}, title_, options_.title_size,
                Anchor::kMiddle, kBlack);
  }
}

int Figure::Clutter(const PixelRect& box, const DataTransform& t) const {
  int hits = 0;
  for (const Series& s : series_) {
    switch (s.kind) {
      case Kind::kLine:
        for (std::size_t i = 1; i < s.xs.size(); ++i) {
          const bool finite = std::isfinite(s.xs[i - 1]) && std::isfinite(s.ys[i - 1]) &&
                              std::isfinite(s.xs[i]) && std::isfinite(s.ys[i]);
          if (finite &&
              Crosses(t.ToPixel(s.xs[i - 1], s.ys[i - 1]), t.ToPixel(s.xs[i], s.ys[i]), box)) {
            ++hits;
          }
        }
        break;
      case Kind::kScatter:
        for (std::size_t i = 0; i < s.xs.size(); ++i) {
          if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i]) &&
              Inside(t.ToPixel(s.xs[i], s.ys[i]), box)) {
            ++hits;
          }
        }
        break;
      case Kind::kBars:
        for (std::size_t i = 0; i < s.xs.size(); ++i) {
          if (s.ys[i] > 0 &&
              Overlaps(t.ToPixelRect(s.xs[i], 0.0, s.xs[i] + s.bar_width, s.ys[i]), box)) {
            ++hits;
          }
        }
        break;
      case Kind::kRect:
        if (Overlaps(t.ToPixelRect(s.xs[0], s.ys[0], s.xs[1], s.ys[1]), box)) ++hits;
        break;
      case Kind::kMarker: {
        const double x = t.PixelX(s.xs[0]);
        if (x >= box.x && x <= box.x + box.width) ++hits;
        break;
      }
      case Kind::kCustom:
        break;  // unknown content: no opinion
    }
  }
  return hits;
}

void Figure::DrawLegend(Canvas& canvas, const DataTransform& t) const {
  const PixelRect& area = t.area();
  std::vector<const Series*> entries;
  double text_width = 0;
  for (const Series& s : series_) {
    const bool listed = s.kind == Kind::kLine || s.kind == Kind::kScatter || s.kind == Kind::kBars;
    if (!listed || s.label.empty()) continue;
    entries.push_back(&s);
    text_width = std::max(text_width, TextWidth(s.label, options_.font_size));
  }
  if (entries.empty() || options_.legend == LegendPosition::kNone) return;

  // Box: padding, a swatch, a gap, the widest label, padding; one row per entry.
  constexpr double kPad = 8, kSwatch = 24, kGap = 6, kInset = 8;
  const double row = options_.font_size + 8;
  const double w = kPad + kSwatch + kGap + text_width + kPad;
  const double h = kPad / 2 + row * static_cast<double>(entries.size()) + kPad / 2;
  auto box_at = [&](LegendPosition pos) {
    const bool at_left = pos == LegendPosition::kTopLeft || pos == LegendPosition::kBottomLeft;
    const bool at_top = pos == LegendPosition::kTopLeft || pos == LegendPosition::kTopRight;
    return PixelRect{std::floor(at_left ? area.x + kInset : area.x + area.width - kInset - w),
                     std::floor(at_top ? area.y + kInset : area.y + area.height - kInset - h), w,
                     h};
  };
  PixelRect box = box_at(options_.legend);
  if (options_.legend == LegendPosition::kBest) {
    int fewest = -1;
    for (const LegendPosition pos : {LegendPosition::kTopRight, LegendPosition::kTopLeft,
                                     LegendPosition::kBottomRight, LegendPosition::kBottomLeft}) {
      const PixelRect candidate = box_at(pos);
      const int hits = Clutter(candidate, t);
      if (fewest < 0 || hits < fewest) {
        fewest = hits;
        box = candidate;
      }
    }
  }
  const double x = box.x, y = box.y;

  canvas.FillRect({x, y, w, h}, kWhite, 0.85f);
  canvas.Polyline({{x + 0.5, y + 0.5},
                   {x + w - 0.5, y + 0.5},
                   {x + w - 0.5, y + h - 0.5},
                   {x + 0.5, y + h - 0.5},
                   {x + 0.5, y + 0.5}},
                  kLightGray, 1.0);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Series& s = *entries[i];
    const double cy = y + kPad / 2 + row * (static_cast<double>(i) + 0.5);
    const double sx = x + kPad;
    switch (s.kind) {
      case Kind::kLine:
        canvas.Segment({sx, cy}, {sx + kSwatch, cy}, s.color, std::min(s.size, 4.0));
        break;
      case Kind::kScatter:
        canvas.FillCircle({sx + kSwatch / 2, cy}, std::min(s.size, 5.0), s.color, s.alpha);
        break;
      default:  // bars
        canvas.FillRect({sx, cy - 5, kSwatch, 10}, s.color, s.alpha);
        break;
    }
    canvas.Text({sx + kSwatch + kGap, cy + HalfCap(options_.font_size)}, s.label,
                options_.font_size);
  }
}

Canvas Figure::Render() const {
  Canvas canvas(options_.width, options_.height);
  const DataTransform t = Transform();
  const PixelRect& area = t.area();

  // Grid under everything, at the tick positions.
  if (options_.grid) {
    for (const double v : NiceTicks(t.x_lo(), t.x_hi(), options_.target_ticks)) {
      const double x = Crisp(t.PixelX(v));
      canvas.Segment({x, area.y}, {x, area.y + area.height}, kLightGray, 1.0);
    }
    for (const double v : NiceTicks(t.y_lo(), t.y_hi(), options_.target_ticks)) {
      const double y = Crisp(t.PixelY(v));
      canvas.Segment({area.x, y}, {area.x + area.width, y}, kLightGray, 1.0);
    }
  }
  // Data inside the plot area only; a set range may cut series off.
  canvas.SetClip(area);
  for (const Series& s : series_) DrawSeries(canvas, t, s);
  canvas.ClearClip();
  DrawAxes(canvas, t);
  DrawLegend(canvas, t);
  return canvas;
}

Status Figure::Save(const std::string& path) const { return SaveFigure(Render(), path); }

Status SaveFigure(const Canvas& canvas, const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  using Renderer = StatusOr<std::string> (*)(const Canvas&);
  const Renderer render = ext == ".png"   ? &RenderPng
                          : ext == ".svg" ? &RenderSvg
                          : ext == ".pdf" ? &RenderPdf
                                          : nullptr;
  if (render == nullptr) {
    const std::string found = ext.empty() ? "no extension" : "the extension \"" + ext + "\"";
    return Status::Error("cannot save a figure to " + path + ": " + found +
                         " is not supported; use .png, .svg or .pdf");
  }
  DFC_ASSIGN_OR_RETURN_CTX(const std::string bytes, render(canvas), "saving " + path);
  return WriteFileAtomically(path, bytes);
}

}  // namespace dfc::plot
