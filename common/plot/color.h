// Rgb and the plot palette: 8-bit sRGB colours shared by the canvas, the SVG writer and the
// rasteriser. Opacity is not part of a colour; the primitives that can be translucent carry their
// own alpha, so one palette colour serves both a solid line and a translucent histogram.
//
// Thread-safety: plain values and pure functions; safe from any thread.
#pragma once

#include <cstdint>
#include <string>

namespace dfc::plot {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;

  friend bool operator==(const Rgb&, const Rgb&) = default;
};

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
// Frame, tick labels and text: not pure black, which looks heavy next to thin data lines.
inline constexpr Rgb kDarkGray{51, 51, 51};
// Grid lines: light enough that data drawn over them always wins.
inline constexpr Rgb kLightGray{221, 221, 221};

// Number of distinct colours PaletteColor cycles through.
inline constexpr int kPaletteSize = 10;

// The i-th of kPaletteSize colours chosen to be told apart on white, in print and by most readers
// with a colour-vision deficiency; i wraps around (negative i included), so series i of any plot
// can simply ask for PaletteColor(i).
Rgb PaletteColor(int i);

// "#rrggbb", lower-case hex, as SVG and CSS expect.
std::string HexColor(Rgb c);

}  // namespace dfc::plot
