#include "common/plot/raster.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "common/check.h"
#include "common/plot/font.h"

namespace dfc::plot {
namespace {

// A rectangle by its corners; the paint area of one primitive.
struct Box {
  double x0, y0, x1, y1;
};

Box Intersect(const Box& a, const Box& b) {
  return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
}

// Length of [p, p + 1] inside [lo, hi]: a pixel's coverage by a band, exact for box edges.
double Overlap(int p, double lo, double hi) {
  return std::clamp(std::min(hi, p + 1.0) - std::max(lo, static_cast<double>(p)), 0.0, 1.0);
}

double DistanceToSegment(double px, double py, Point a, Point b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((px - a.x) * dx + (py - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (a.x + t * dx), py - (a.y + t * dy));
}

// A polyline cut into dashes of `dash` px separated by gaps of `dash` px, following the path
// across its corners (the pattern does not restart at each vertex).
std::vector<std::vector<Point>> DashPieces(const std::vector<Point>& points, double dash) {
  std::vector<std::vector<Point>> pieces;
  std::vector<Point> current = {points[0]};
  bool on = true;
  double left = dash;  // length remaining in the current dash or gap
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Point a = points[i - 1], b = points[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double t = 0.0;
    while (len - t > left) {
      t += left;
      const Point p{a.x + (b.x - a.x) * t / len, a.y + (b.y - a.y) * t / len};
      if (on) {
        current.push_back(p);
        pieces.push_back(std::move(current));
      }
      current = {p};
      on = !on;
      left = dash;
    }
    left -= len - t;
    if (on) current.push_back(b);
  }
  if (on && current.size() >= 2) pieces.push_back(std::move(current));
  return pieces;
}

class Painter {
 public:
  explicit Painter(Image* image) : image_(image) {}

  // The clip for the next primitive: the item's rectangle, or the whole image.
  void SetClip(const std::optional<PixelRect>& clip) {
    const Box full{0, 0, static_cast<double>(image_->width), static_cast<double>(image_->height)};
    clip_ = clip
                ? Intersect(full, {clip->x, clip->y, clip->x + clip->width, clip->y + clip->height})
                : full;
  }

  void Paint(const RectShape& r) {
    const Box box{r.rect.x, r.rect.y, r.rect.x + r.rect.width, r.rect.y + r.rect.height};
    ForEachPixel(box, [&](int x, int y) {
      Blend(x, y, r.fill, r.alpha * Overlap(x, box.x0, box.x1) * Overlap(y, box.y0, box.y1));
    });
  }

  void Paint(const PolylineShape& p) {
    // Below one pixel a stroke keeps a one-pixel footprint and fades instead of thinning, which
    // reads as a thinner line without breaking up into dots.
    const double half = std::max(p.width, 1.0) / 2;
    const double strength = std::min(p.width, 1.0);
    const std::vector<std::vector<Point>> pieces =
        p.dash > 0 ? DashPieces(p.points, p.dash) : std::vector<std::vector<Point>>{p.points};

    // Coverage of the whole polyline in its clipped bounding box, then one blend per pixel.
    Box box{p.points[0].x, p.points[0].y, p.points[0].x, p.points[0].y};
    for (const Point& q : p.points) {
      box = {std::min(box.x0, q.x), std::min(box.y0, q.y), std::max(box.x1, q.x),
             std::max(box.y1, q.y)};
    }
    const Box area = PixelRange(Grow(box, half + 1));
    const int w = static_cast<int>(area.x1 - area.x0), h = static_cast<int>(area.y1 - area.y0);
    if (w <= 0 || h <= 0) return;
    std::vector<float> coverage(static_cast<std::size_t>(w) * h, 0.0f);
    for (const std::vector<Point>& piece : pieces) {
      for (std::size_t i = 1; i < piece.size(); ++i) {
        const Point a = piece[i - 1], b = piece[i];
        const Box seg = Intersect(PixelRange(Grow({std::min(a.x, b.x), std::min(a.y, b.y),
                                                   std::max(a.x, b.x), std::max(a.y, b.y)},
                                                  half + 1)),
                                  area);
        for (int y = static_cast<int>(seg.y0); y < static_cast<int>(seg.y1); ++y) {
          for (int x = static_cast<int>(seg.x0); x < static_cast<int>(seg.x1); ++x) {
            const double d = DistanceToSegment(x + 0.5, y + 0.5, a, b);
            const auto c = static_cast<float>(strength * std::clamp(half + 0.5 - d, 0.0, 1.0));
            float& cell = coverage[static_cast<std::size_t>(y - static_cast<int>(area.y0)) * w +
                                   (x - static_cast<int>(area.x0))];
            cell = std::max(cell, c);
          }
        }
      }
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float c = coverage[static_cast<std::size_t>(y) * w + x];
        if (c > 0)
          Blend(x + static_cast<int>(area.x0), y + static_cast<int>(area.y0), p.color, p.alpha * c);
      }
    }
  }

  void Paint(const CircleShape& c) {
    const double half = c.filled ? 0.0 : std::max(c.stroke_width, 1.0) / 2;
    const double strength = c.filled ? 1.0 : std::min(c.stroke_width, 1.0);
    const Box box = Grow({c.center.x, c.center.y, c.center.x, c.center.y}, c.radius + half + 1);
    ForEachPixel(box, [&](int x, int y) {
      const double r = std::hypot(x + 0.5 - c.center.x, y + 0.5 - c.center.y);
      // Signed distance to the disc's edge, or unsigned distance to the ring's centre line.
      const double d = c.filled ? r - c.radius : std::abs(r - c.radius) - half;
      Blend(x, y, c.color, c.alpha * strength * std::clamp(0.5 - d, 0.0, 1.0));
    });
  }

  void Paint(const TextShape& t) {
    const int s = FontScale(t.size_px);
    const int width = BitmapTextWidth(t.text, t.size_px);
    // u runs along the reading direction from the anchor, v down the glyph from the cap line;
    // both in whole pixels so every font pixel lands on s x s image pixels exactly.
    int u = t.anchor == Anchor::kStart ? 0 : t.anchor == Anchor::kMiddle ? -width / 2 : -width;
    const int ox = static_cast<int>(std::lround(t.position.x));
    const int oy = static_cast<int>(std::lround(t.position.y));
    for (const char ch : t.text) {
      if ((static_cast<unsigned char>(ch) & 0xC0) == 0x80) continue;  // inside a UTF-8 sequence
      const GlyphRows& rows = Glyph(ch);
      for (int r = 0; r < kGlyphHeight; ++r) {
        for (int k = 0; k < kGlyphWidth; ++k) {
          if ((rows[r] & (0x10 >> k)) == 0) continue;
          const int du = u + k * s;                  // along the text
          const int dv = -kGlyphHeight * s + r * s;  // across it, negative above the baseline
          // Vertical text is turned anticlockwise: along-text is up (-y), down-glyph is +x.
          const int x0 = t.vertical ? ox + dv : ox + du;
          const int y0 = t.vertical ? oy - du - s : oy + dv;
          const Box block{static_cast<double>(x0), static_cast<double>(y0),
                          static_cast<double>(x0 + s), static_cast<double>(y0 + s)};
          ForEachPixel(block, [&](int x, int y) { Blend(x, y, t.color, 1.0); });
        }
      }
      u += kGlyphAdvance * s;
    }
  }

 private:
  static Box Grow(const Box& b, double by) { return {b.x0 - by, b.y0 - by, b.x1 + by, b.y1 + by}; }

  // The whole pixels touching `box` and the clip, as [x0, x1) x [y0, y1).
  Box PixelRange(const Box& box) const {
    const Box b = Intersect(box, clip_);
    return {std::floor(b.x0), std::floor(b.y0), std::ceil(b.x1), std::ceil(b.y1)};
  }

  template <typename F>
  void ForEachPixel(const Box& box, F&& f) const {
    const Box r = PixelRange(box);
    for (int y = static_cast<int>(r.y0); y < static_cast<int>(r.y1); ++y) {
      for (int x = static_cast<int>(r.x0); x < static_cast<int>(r.x1); ++x) f(x, y);
    }
  }

  // Mixes `c` into pixel (x, y) by `amount`, scaled by how much of the pixel the clip keeps.
  void Blend(int x, int y, Rgb c, double amount) {
    amount *= Overlap(x, clip_.x0, clip_.x1) * Overlap(y, clip_.y0, clip_.y1);
    if (amount <= 0) return;
    amount = std::min(amount, 1.0);
    std::uint8_t* px = &image_->rgb[(static_cast<std::size_t>(y) * image_->width + x) * 3];
    const std::uint8_t src[3] = {c.r, c.g, c.b};
    for (int i = 0; i < 3; ++i) {
      px[i] = static_cast<std::uint8_t>(std::lround(px[i] + (src[i] - px[i]) * amount));
    }
  }

  Image* image_;
  Box clip_{};  // in force for the primitive being painted; always inside the image
};

}  // namespace

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  DFC_CHECK(w >= 0 && h >= 0) << "image size " << w << "x" << h;
  rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

Rgb Image::At(int x, int y) const {
  DFC_CHECK(x >= 0 && x < width && y >= 0 && y < height) << "pixel " << x << "," << y;
  const std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  return {p[0], p[1], p[2]};
}

void Image::Set(int x, int y, Rgb c) {
  DFC_CHECK(x >= 0 && x < width && y >= 0 && y < height) << "pixel " << x << "," << y;
  std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

Image RasterizeCanvas(const Canvas& canvas) {
  Image image(canvas.width(), canvas.height(), kWhite);
  Painter painter(&image);
  for (const DrawItem& item : canvas.items()) {
    painter.SetClip(item.clip);
    std::visit([&](const auto& shape) { painter.Paint(shape); }, item.shape);
  }
  return image;
}

}  // namespace dfc::plot
