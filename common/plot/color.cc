#include "common/plot/color.h"

#include <array>

namespace dfc::plot {

Rgb PaletteColor(int i) {
  // Ordered so that the first few, the ones most plots use, differ in hue and lightness both.
  static constexpr std::array<Rgb, kPaletteSize> kPalette = {{
      {31, 119, 180},   // blue
      {255, 127, 14},   // orange
      {44, 160, 44},    // green
      {214, 39, 40},    // red
      {148, 103, 189},  // purple
      {140, 86, 75},    // brown
      {227, 119, 194},  // pink
      {127, 127, 127},  // gray
      {188, 189, 34},   // olive
      {23, 190, 207},   // cyan
  }};
  const int k = ((i % kPaletteSize) + kPaletteSize) % kPaletteSize;
  return kPalette[static_cast<std::size_t>(k)];
}

std::string HexColor(Rgb c) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s = "#";
  for (const std::uint8_t v : {c.r, c.g, c.b}) {
    s += kDigits[v >> 4];
    s += kDigits[v & 0xF];
  }
  return s;
}

}  // namespace dfc::plot
