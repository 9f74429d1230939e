#include "common/plot/svg.h"

#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

namespace dfc::plot {
namespace {

// A coordinate with at most 2 decimals (a hundredth of a pixel is below anything visible) and no
// trailing zeros, which keeps documents of long curves small.
std::string Num(double v) {
  const double rounded = std::round(v * 100.0) / 100.0;
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), rounded == 0.0 ? 0.0 : rounded,
                                       std::chars_format::fixed, 2);
  std::string_view s(buf, static_cast<std::size_t>(end - buf));
  while (s.ends_with('0')) s.remove_suffix(1);
  if (s.ends_with('.')) s.remove_suffix(1);
  return std::string(s);
}

std::string Attr(std::string_view name, const std::string& value) {
  std::string s = " ";
  s += name;
  s += "=\"";
  s += value;
  s += '"';
  return s;
}

// SVG's default opacity is 1, so the attribute is written only when it changes something.
std::string OpacityAttr(std::string_view name, float alpha) {
  return alpha < 1.0f ? Attr(name, Num(alpha)) : std::string();
}

std::string_view AnchorName(Anchor a) {
  switch (a) {
    case Anchor::kStart:
      return "start";
    case Anchor::kMiddle:
      return "middle";
    case Anchor::kEnd:
      return "end";
  }
  return "start";
}

bool SameRect(const PixelRect& a, const PixelRect& b) {
  return a.x == b.x && a.y == b.y && a.width == b.width && a.height == b.height;
}

std::string RectElement(const RectShape& r) {
  return "<rect" + Attr("x", Num(r.rect.x)) + Attr("y", Num(r.rect.y)) +
         Attr("width", Num(r.rect.width)) + Attr("height", Num(r.rect.height)) +
         Attr("fill", HexColor(r.fill)) + OpacityAttr("fill-opacity", r.alpha);
}

std::string PolylineElement(const PolylineShape& p) {
  std::string points;
  for (const Point& q : p.points) {
    if (!points.empty()) points += ' ';
    points += Num(q.x) + "," + Num(q.y);
  }
  std::string s = "<polyline" + Attr("points", points) + Attr("fill", "none") +
                  Attr("stroke", HexColor(p.color)) + Attr("stroke-width", Num(p.width)) +
                  Attr("stroke-linejoin", "round") + OpacityAttr("stroke-opacity", p.alpha);
  // Round caps on dashes too: the rasteriser draws every dash as a capsule, so both outputs show
  // the same (slightly longer) dashes and (shorter) gaps.
  s += Attr("stroke-linecap", "round");
  if (p.dash > 0) s += Attr("stroke-dasharray", Num(p.dash));
  return s;
}

std::string CircleElement(const CircleShape& c) {
  std::string s = "<circle" + Attr("cx", Num(c.center.x)) + Attr("cy", Num(c.center.y)) +
                  Attr("r", Num(c.radius));
  if (c.filled) return s + Attr("fill", HexColor(c.color)) + OpacityAttr("fill-opacity", c.alpha);
  return s + Attr("fill", "none") + Attr("stroke", HexColor(c.color)) +
         Attr("stroke-width", Num(c.stroke_width)) + OpacityAttr("stroke-opacity", c.alpha);
}

// Text is the one element with content, so it closes itself.
std::string TextElement(const TextShape& t, const std::string& clip_attr) {
  std::string s = "<text" + Attr("x", Num(t.position.x)) + Attr("y", Num(t.position.y)) +
                  Attr("font-family", "sans-serif") + Attr("font-size", Num(t.size_px)) +
                  Attr("text-anchor", std::string(AnchorName(t.anchor))) +
                  Attr("fill", HexColor(t.color));
  if (t.vertical) {
    s += Attr("transform", "rotate(-90 " + Num(t.position.x) + " " + Num(t.position.y) + ")");
  }
  return s + clip_attr + ">" + XmlEscape(t.text) + "</text>\n";
}

}  // namespace

std::string RenderSvg(const Canvas& canvas) {
  const std::string w = std::to_string(canvas.width());
  const std::string h = std::to_string(canvas.height());

  // One clipPath per distinct rectangle; a figure uses the same plot-area clip for every series.
  std::vector<PixelRect> clips;
  std::vector<int> clip_of_item;
  for (const DrawItem& item : canvas.items()) {
    int id = -1;
    if (item.clip) {
      for (std::size_t i = 0; i < clips.size() && id < 0; ++i) {
        if (SameRect(clips[i], *item.clip)) id = static_cast<int>(i);
      }
      if (id < 0) {
        id = static_cast<int>(clips.size());
        clips.push_back(*item.clip);
      }
    }
    clip_of_item.push_back(id);
  }

  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"" + Attr("width", w) +
         Attr("height", h) + Attr("viewBox", "0 0 " + w + " " + h) + ">\n";
  if (!clips.empty()) {
    svg += "<defs>\n";
    for (std::size_t i = 0; i < clips.size(); ++i) {
      const PixelRect& c = clips[i];
      svg += "<clipPath id=\"clip" + std::to_string(i) + "\"><rect" + Attr("x", Num(c.x)) +
             Attr("y", Num(c.y)) + Attr("width", Num(c.width)) + Attr("height", Num(c.height)) +
             "/></clipPath>\n";
    }
    svg += "</defs>\n";
  }
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";

  for (std::size_t i = 0; i < canvas.items().size(); ++i) {
    const std::string clip_attr =
        clip_of_item[i] < 0
            ? std::string()
            : Attr("clip-path", "url(#clip" + std::to_string(clip_of_item[i]) + ")");
    const Shape& shape = canvas.items()[i].shape;
    if (const auto* r = std::get_if<RectShape>(&shape)) {
      svg += RectElement(*r) + clip_attr + "/>\n";
    } else if (const auto* p = std::get_if<PolylineShape>(&shape)) {
      svg += PolylineElement(*p) + clip_attr + "/>\n";
    } else if (const auto* c = std::get_if<CircleShape>(&shape)) {
      svg += CircleElement(*c) + clip_attr + "/>\n";
    } else {
      svg += TextElement(std::get<TextShape>(shape), clip_attr);
    }
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace dfc::plot
