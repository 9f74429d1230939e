// SelectFigureFont: the one place that sets the figures' font on a cairo context, for the painter
// (render.cc) and the measurer (text.cc), so what is measured is what is drawn. Internal to
// common/plot: only dfc_plot's own files see cairo's headers (common/CMakeLists.txt).
//
// Thread-safety: acts only on `cr`, which the caller owns.
#pragma once

#include <cairo.h>

namespace dfc::plot {

// Selects kFontFamily (text.h) at `size_px` on `cr`, with the font options every output uses:
// grey anti-aliasing, no hinting.
void SelectFigureFont(cairo_t* cr, double size_px);

}  // namespace dfc::plot
