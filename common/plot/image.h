// Image: an 8-bit RGB picture, the raster form of a Canvas (RasterizeCanvas, render.h), and
// DecodePng, which reads a PNG file's bytes (any colour type libpng reads, through cairo) back
// into one, so tests and tools can look at the pixels of a figure that was written to disk.
//
// Thread-safety: an Image is a plain value; DecodePng is a pure function.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/plot/color.h"
#include "common/status.h"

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

// The pixels of a PNG file's bytes, composited over white where the PNG has an alpha channel.
// Errors say that the bytes are not a PNG cairo can read.
StatusOr<Image> DecodePng(const std::string& png);

}  // namespace dfc::plot
