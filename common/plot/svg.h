// RenderSvg: a Canvas as a standalone SVG 1.1 document (XML declaration, one <svg> element with
// width, height and viewBox in pixels, a white background rectangle, then the primitives in
// painting order). Text is XML-escaped and set in the viewer's sans-serif font; clip rectangles
// become <clipPath>s in <defs>, one per distinct rectangle.
//
// Thread-safety: a pure function of the canvas.
#pragma once

#include <string>

#include "common/plot/canvas.h"
#include "common/xml_escape.h"

namespace dfc::plot {

std::string RenderSvg(const Canvas& canvas);

using ::dfc::XmlEscape;  // common/xml_escape.h

}  // namespace dfc::plot
