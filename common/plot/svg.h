// RenderSvg: a Canvas as a standalone SVG 1.1 document (XML declaration, one <svg> element with
// width, height and viewBox in pixels, a white background rectangle, then the primitives in
// painting order). Text is XML-escaped and set in the viewer's sans-serif font; clip rectangles
// become <clipPath>s in <defs>, one per distinct rectangle.
//
// Thread-safety: a pure function of the canvas.
#pragma once

#include <string>

#include "common/plot/canvas.h"

namespace dfc::plot {

std::string RenderSvg(const Canvas& canvas);

// `text` with & < > " ' replaced by their XML entities, safe in element content and attributes.
std::string XmlEscape(const std::string& text);

}  // namespace dfc::plot
