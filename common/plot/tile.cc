#include "common/plot/tile.h"

#include <algorithm>
#include <type_traits>
#include <utility>
#include <variant>

#include "common/check.h"

namespace dfc::plot {
namespace {

PixelRect Moved(PixelRect r, double dx, double dy) {
  r.x += dx;
  r.y += dy;
  return r;
}

Point Moved(Point p, double dx, double dy) { return {p.x + dx, p.y + dy}; }

// Re-adds `item` to `page`, moved by (dx, dy), through the same calls that recorded it.
void CopyItem(const DrawItem& item, double dx, double dy, Canvas& page) {
  if (item.clip) {
    page.SetClip(Moved(*item.clip, dx, dy));
  } else {
    page.ClearClip();
  }
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, RectShape>) {
          page.FillRect(Moved(s.rect, dx, dy), s.fill, s.alpha);
        } else if constexpr (std::is_same_v<T, PolylineShape>) {
          std::vector<Point> points;
          points.reserve(s.points.size());
          for (const Point& p : s.points) points.push_back(Moved(p, dx, dy));
          page.Polyline(std::move(points), s.color, s.width, s.alpha, s.dash);
        } else if constexpr (std::is_same_v<T, PolygonShape>) {
          std::vector<Point> points;
          points.reserve(s.points.size());
          for (const Point& p : s.points) points.push_back(Moved(p, dx, dy));
          page.FillPolygon(std::move(points), s.fill, s.alpha);
        } else if constexpr (std::is_same_v<T, CircleShape>) {
          if (s.filled) {
            page.FillCircle(Moved(s.center, dx, dy), s.radius, s.color, s.alpha);
          } else {
            page.StrokeCircle(Moved(s.center, dx, dy), s.radius, s.color, s.stroke_width, s.alpha);
          }
        } else {
          page.Text(Moved(s.position, dx, dy), s.text, s.size_px, s.anchor, s.color, s.vertical);
        }
      },
      item.shape);
}

}  // namespace

int MaxTilesPerPage(int tile_width, int tile_height, int columns) {
  DFC_CHECK(tile_width >= 1 && tile_height >= 1 && columns >= 1);
  if (static_cast<long long>(tile_width) * columns > Canvas::kMaxSide) return 0;
  return columns * (Canvas::kMaxSide / tile_height);
}

Canvas TileCanvases(const std::vector<Canvas>& tiles, int columns) {
  DFC_CHECK(!tiles.empty() && columns >= 1);
  int cell_w = 0, cell_h = 0;
  for (const Canvas& t : tiles) {
    cell_w = std::max(cell_w, t.width());
    cell_h = std::max(cell_h, t.height());
  }
  const int n = static_cast<int>(tiles.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  DFC_CHECK(static_cast<long long>(cell_w) * cols <= Canvas::kMaxSide &&
            static_cast<long long>(cell_h) * rows <= Canvas::kMaxSide)
      << n << " tiles of " << cell_w << "x" << cell_h << " px do not fit one canvas";
  Canvas page(cell_w * cols, cell_h * rows);
  for (int k = 0; k < n; ++k) {
    const double dx = static_cast<double>((k % cols) * cell_w);
    const double dy = static_cast<double>((k / cols) * cell_h);
    for (const DrawItem& item : tiles[static_cast<std::size_t>(k)].items()) {
      CopyItem(item, dx, dy, page);
    }
  }
  page.ClearClip();
  return page;
}

}  // namespace dfc::plot
