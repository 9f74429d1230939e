// Rendering a Canvas with cairo: one painter (the primitives in order, each with its clip) drives
// cairo's image, SVG and PDF surfaces, so the three outputs show the same picture. Lines get round
// joins and caps, everything is anti-aliased, and text is set in DejaVu Sans (text.h). Blending is
// in sRGB values, as most viewers do.
//
//   RasterizeCanvas  the canvas as an RGB Image (what a PNG holds; tests probe its pixels)
//   RenderPng        PNG file bytes: 8-bit RGB
//   RenderSvg        SVG 1.1 document, sized in px; text is drawn as glyph outlines, so the SVG
//                    looks the same without the font installed
//   RenderPdf        PDF, one page of width x height points
//
// Errors are cairo's (out of memory), named with what was being drawn.
//
// Thread-safety: pure functions of the canvas; concurrent calls on one canvas are fine.
#pragma once

#include <string>

#include "common/plot/canvas.h"
#include "common/plot/image.h"
#include "common/status.h"

namespace dfc::plot {

Image RasterizeCanvas(const Canvas& canvas);
StatusOr<std::string> RenderPng(const Canvas& canvas);
StatusOr<std::string> RenderSvg(const Canvas& canvas);
StatusOr<std::string> RenderPdf(const Canvas& canvas);

}  // namespace dfc::plot
