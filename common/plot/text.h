// The figures' font and text measurement. Every figure sets its text in one family, DejaVu Sans
// (Debian's fonts-dejavu-core, installed by deploy/install-deps.sh), through cairo's font
// selection, so a figure's layout and pixels do not depend on what else a machine has installed.
// Glyph metrics are unhinted, so a label's width is the same at every position and in PNG, SVG
// and PDF alike.
//
// Thread-safety: TextWidth may be called from any thread (each call measures on its own cairo
// context).
#pragma once

#include <string>

namespace dfc::plot {

inline constexpr char kFontFamily[] = "DejaVu Sans";

// How far `text` (UTF-8) advances at `size_px`, in pixels: what legends and margins leave room for.
double TextWidth(const std::string& text, double size_px);

}  // namespace dfc::plot
