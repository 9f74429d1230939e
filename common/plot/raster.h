// Image and RasterizeCanvas: a Canvas painted into an 8-bit RGB image, the input of WritePng.
//
// The rasteriser is a coverage painter: for every pixel in a primitive's bounding box it computes
// how much of the pixel the primitive covers (1 inside, 0 outside, a ramp one pixel wide across
// the edge, which anti-aliases) and blends the colour in with coverage x alpha. Strokes use the
// distance from the pixel centre to the path, so thick lines get round joins and caps for free,
// and a polyline's coverage is the maximum over its segments, so a translucent line is not darker
// where its segments overlap. Text uses the bitmap font of font.h, at an integer scale and on
// whole pixels. Blending is in sRGB values, as most viewers do.
//
// Thread-safety: RasterizeCanvas is a pure function; an Image is a plain value.
#pragma once

#include <cstdint>
#include <vector>

#include "common/plot/canvas.h"
#include "common/plot/color.h"

namespace dfc::plot {

struct Image {
  Image() = default;
  Image(int w, int h, Rgb fill = kWhite);

  // 0 <= x < width, 0 <= y < height (a DFC_CHECK).
  Rgb At(int x, int y) const;
  void Set(int x, int y, Rgb c);

  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3 bytes, rows top to bottom, r g b per pixel
};

// A canvas.width() x canvas.height() image: white, then the primitives in order.
Image RasterizeCanvas(const Canvas& canvas);

}  // namespace dfc::plot
