// The rasteriser's built-in bitmap font: 5x7-pixel glyphs on a 6-pixel advance, for digits, A-Z,
// space and the punctuation plot labels use (. , - + : % ( ) / = _ ? ! ' * < > [ ] # & |).
// Lower-case letters use the upper-case glyphs and any other character (UTF-8 sequences included)
// shows as '?', so every label renders, legibly if shouting. A requested font size maps to an
// integer scale factor, which keeps the glyphs crisp at every size.
//
// Thread-safety: constant data and pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace dfc::plot {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;  // glyph plus one column of spacing

// Seven rows, top first; bit 4 (0x10) is the leftmost column.
using GlyphRows = std::array<std::uint8_t, kGlyphHeight>;

const GlyphRows& Glyph(char c);

// The integer scale at which the glyphs' 7-pixel cap height best matches a font of `size_px`
// (cap height about 0.7 em): 1 below 15 px, 2 below 25 px, ...; never below 1.
int FontScale(double size_px);

// Characters `text` draws as: bytes, except that a UTF-8 multi-byte sequence counts once (and draws
// as '?').
int GlyphCount(const std::string& text);

// Width in pixels of `text` drawn by the rasteriser at `size_px`.
int BitmapTextWidth(const std::string& text, double size_px);

// A layout estimate that holds for both outputs: the wider of the bitmap width and a typical
// sans-serif width (0.6 em per character), so legends and margins fit in SVG and PNG alike.
double EstimateTextWidth(const std::string& text, double size_px);

}  // namespace dfc::plot
