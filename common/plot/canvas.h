// Canvas: a width x height image described as a list of vector primitives in pixel coordinates
// (origin top-left, x right, y down, one unit = one output pixel). It owns the primitives and
// nothing else; render.h paints the same list with cairo into a PNG, an SVG or a PDF (or an RGB
// Image), so every output shows the same picture. Figure (figure.h) draws axes
// and data onto a Canvas.
//
// Call order: construct, add primitives (later ones paint over earlier ones), then render any
// number of times. The background is white. SetClip / ClearClip set the clip rectangle for the
// primitives added after them, so a plot's data can be kept inside its axes.
//
// Coordinates and sizes must be finite (a DFC_CHECK): callers drawing user data (NaNs in a
// learning curve) drop or break at non-finite points before they reach the canvas.
//
// Thread-safety: none while adding; concurrent renders of an unchanging Canvas are fine.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/plot/color.h"

namespace dfc::plot {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// An axis-aligned rectangle: top-left corner and size, in pixels.
struct PixelRect {
  double x = 0.0;
  double y = 0.0;
  double width = 0.0;
  double height = 0.0;
};

// Where a text's position lies along its reading direction.
enum class Anchor { kStart, kMiddle, kEnd };

struct RectShape {
  PixelRect rect;
  Rgb fill;
  float alpha = 1.0f;
};

// Drawn with round joins and round caps, so a thick zig-zag has no notches or spikes.
struct PolylineShape {
  std::vector<Point> points;
  Rgb color;
  double width = 1.0;  // stroke width in px
  float alpha = 1.0f;
  // > 0: dashes of this length in px with equal gaps (plus round caps, in both outputs); 0: solid.
  double dash = 0.0;
};

// Filled by the non-zero rule; the outline closes from the last point back to the first. One fill
// of the whole shape, so a translucent band is even where its outline folds over itself.
struct PolygonShape {
  std::vector<Point> points;
  Rgb fill;
  float alpha = 1.0f;
};

struct CircleShape {
  Point center;
  double radius = 1.0;
  Rgb color;
  bool filled = true;
  double stroke_width = 1.0;  // used when !filled
  float alpha = 1.0f;
};

struct TextShape {
  Point position;  // on the baseline, at the point the anchor names
  std::string text;
  double size_px = 12.0;  // font size (em) in px, set in DejaVu Sans (text.h)
  Anchor anchor = Anchor::kStart;
  Rgb color;
  bool vertical = false;  // rotated 90 degrees anticlockwise: reads bottom to top (y labels)
};

using Shape = std::variant<RectShape, PolylineShape, PolygonShape, CircleShape, TextShape>;

// A recorded primitive and the clip rectangle in force when it was added.
struct DrawItem {
  Shape shape;
  std::optional<PixelRect> clip;
};

class Canvas {
 public:
  // width, height >= 1 and at most kMaxSide (a DFC_CHECK).
  Canvas(int width, int height);

  static constexpr int kMaxSide = 1 << 14;

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<DrawItem>& items() const { return items_; }

  // Primitives added after SetClip are drawn only inside `clip`, until ClearClip.
  void SetClip(const PixelRect& clip);
  void ClearClip() { clip_.reset(); }

  // A negative width or height extends the rectangle left or up from (x, y).
  void FillRect(const PixelRect& rect, Rgb fill, float alpha = 1.0f);
  // Fewer than two points draws nothing.
  void Polyline(std::vector<Point> points, Rgb color, double width, float alpha = 1.0f,
                double dash = 0.0);
  void Segment(Point a, Point b, Rgb color, double width, float alpha = 1.0f, double dash = 0.0);
  // Fewer than three points draws nothing.
  void FillPolygon(std::vector<Point> points, Rgb fill, float alpha = 1.0f);
  void FillCircle(Point center, double radius, Rgb fill, float alpha = 1.0f);
  void StrokeCircle(Point center, double radius, Rgb color, double width, float alpha = 1.0f);
  void Text(Point position, std::string text, double size_px, Anchor anchor = Anchor::kStart,
            Rgb color = kDarkGray, bool vertical = false);

 private:
  void Add(Shape shape);

  int width_;
  int height_;
  std::optional<PixelRect> clip_;  // applied to primitives added while set
  std::vector<DrawItem> items_;    // in painting order
};

}  // namespace dfc::plot
