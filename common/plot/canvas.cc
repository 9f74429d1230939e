#include "common/plot/canvas.h"

#include <cmath>
#include <utility>

#include "common/check.h"

namespace dfc::plot {
namespace {

bool Finite(double v) { return std::isfinite(v); }
bool Finite(Point p) { return Finite(p.x) && Finite(p.y); }
bool Finite(const PixelRect& r) {
  return Finite(r.x) && Finite(r.y) && Finite(r.width) && Finite(r.height);
}
bool ValidAlpha(float a) { return a >= 0.0f && a <= 1.0f; }

}  // namespace

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  DFC_CHECK(width >= 1 && height >= 1 && width <= kMaxSide && height <= kMaxSide)
      << "canvas size " << width << "x" << height << " outside 1.." << kMaxSide;
}

void Canvas::SetClip(const PixelRect& clip) {
  DFC_CHECK(Finite(clip) && clip.width >= 0 && clip.height >= 0) << "bad clip rectangle";
  clip_ = clip;
}

void Canvas::Add(Shape shape) { items_.push_back({std::move(shape), clip_}); }

void Canvas::FillRect(const PixelRect& rect, Rgb fill, float alpha) {
  DFC_CHECK(Finite(rect) && ValidAlpha(alpha)) << "bad rectangle";
  // A negative size extends left / up, so callers may pass corners in either order.
  PixelRect r = rect;
  if (r.width < 0) r = {r.x + r.width, r.y, -r.width, r.height};
  if (r.height < 0) r = {r.x, r.y + r.height, r.width, -r.height};
  Add(RectShape{r, fill, alpha});
}

void Canvas::Polyline(std::vector<Point> points, Rgb color, double width, float alpha,
                      double dash) {
  for (const Point& p : points) DFC_CHECK(Finite(p)) << "non-finite polyline point";
  DFC_CHECK(Finite(width) && width > 0 && ValidAlpha(alpha) && Finite(dash) && dash >= 0)
      << "bad polyline style";
  if (points.size() < 2) return;
  Add(PolylineShape{std::move(points), color, width, alpha, dash});
}

void Canvas::Segment(Point a, Point b, Rgb color, double width, float alpha, double dash) {
  Polyline({a, b}, color, width, alpha, dash);
}

void Canvas::FillPolygon(std::vector<Point> points, Rgb fill, float alpha) {
  for (const Point& p : points) DFC_CHECK(Finite(p)) << "non-finite polygon point";
  DFC_CHECK(ValidAlpha(alpha)) << "bad polygon alpha";
  if (points.size() < 3) return;
  Add(PolygonShape{std::move(points), fill, alpha});
}

void Canvas::FillCircle(Point center, double radius, Rgb fill, float alpha) {
  DFC_CHECK(Finite(center) && Finite(radius) && radius >= 0 && ValidAlpha(alpha)) << "bad circle";
  Add(CircleShape{center, radius, fill, /*filled=*/true, /*stroke_width=*/0.0, alpha});
}

void Canvas::StrokeCircle(Point center, double radius, Rgb color, double width, float alpha) {
  DFC_CHECK(Finite(center) && Finite(radius) && radius >= 0 && Finite(width) && width > 0 &&
            ValidAlpha(alpha))
      << "bad circle";
  Add(CircleShape{center, radius, color, /*filled=*/false, width, alpha});
}

void Canvas::Text(Point position, std::string text, double size_px, Anchor anchor, Rgb color,
                  bool vertical) {
  DFC_CHECK(Finite(position) && Finite(size_px) && size_px > 0) << "bad text placement";
  if (text.empty()) return;
  Add(TextShape{position, std::move(text), size_px, anchor, color, vertical});
}

}  // namespace dfc::plot
