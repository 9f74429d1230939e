#include "common/plot/render.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <cmath>
#include <numbers>
#include <type_traits>
#include <variant>

#include "common/plot/cairo_font.h"

namespace dfc::plot {
namespace {

// The open path through `points` (at least one), for a stroke or, closed, a fill.
void TracePath(cairo_t* cr, const std::vector<Point>& points) {
  cairo_move_to(cr, points[0].x, points[0].y);
  for (std::size_t i = 1; i < points.size(); ++i) cairo_line_to(cr, points[i].x, points[i].y);
}

void SetSource(cairo_t* cr, Rgb c, float alpha) {
  cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, alpha);
}

void PaintText(cairo_t* cr, const TextShape& t) {
  SelectFigureFont(cr, t.size_px);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, t.text.c_str(), &extents);
  const double shift = t.anchor == Anchor::kStart    ? 0.0
                       : t.anchor == Anchor::kMiddle ? -0.5 * extents.x_advance
                                                     : -extents.x_advance;
  cairo_translate(cr, t.position.x, t.position.y);
  // Anticlockwise on screen (y down): reads bottom to top.
  if (t.vertical) cairo_rotate(cr, -0.5 * std::numbers::pi);
  cairo_move_to(cr, shift, 0.0);
  SetSource(cr, t.color, 1.0f);
  cairo_show_text(cr, t.text.c_str());
}

void PaintItem(cairo_t* cr, const DrawItem& item) {
  cairo_save(cr);
  if (item.clip) {
    cairo_rectangle(cr, item.clip->x, item.clip->y, item.clip->width, item.clip->height);
    cairo_clip(cr);
  }
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, RectShape>) {
          cairo_rectangle(cr, s.rect.x, s.rect.y, s.rect.width, s.rect.height);
          SetSource(cr, s.fill, s.alpha);
          cairo_fill(cr);
        } else if constexpr (std::is_same_v<T, PolylineShape>) {
          TracePath(cr, s.points);
          cairo_set_line_width(cr, s.width);
          cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
          cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
          if (s.dash > 0) cairo_set_dash(cr, &s.dash, 1, 0.0);
          // One stroke of the whole path: a translucent line is not darker where it crosses itself.
          SetSource(cr, s.color, s.alpha);
          cairo_stroke(cr);
        } else if constexpr (std::is_same_v<T, PolygonShape>) {
          TracePath(cr, s.points);
          cairo_close_path(cr);
          SetSource(cr, s.fill, s.alpha);
          cairo_fill(cr);
        } else if constexpr (std::is_same_v<T, CircleShape>) {
          cairo_new_sub_path(cr);
          cairo_arc(cr, s.center.x, s.center.y, s.radius, 0.0, 2 * std::numbers::pi);
          SetSource(cr, s.color, s.alpha);
          if (s.filled) {
            cairo_fill(cr);
          } else {
            cairo_set_line_width(cr, s.stroke_width);
            cairo_stroke(cr);
          }
        } else {
          PaintText(cr, s);
        }
      },
      item.shape);
  cairo_restore(cr);
}

// White, then every item in painting order.
void Paint(cairo_t* cr, const Canvas& canvas) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  for (const DrawItem& item : canvas.items()) PaintItem(cr, item);
}

cairo_status_t AppendBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

Status CairoStatus(cairo_status_t status, const char* what) {
  if (status == CAIRO_STATUS_SUCCESS) return Status::Ok();
  return Status::Error(std::string("cairo could not draw the figure as ") + what + ": " +
                       cairo_status_to_string(status));
}

// Paints onto a stream surface (SVG or PDF) that appends to `out`, and finishes it.
Status PaintVector(cairo_surface_t* surface, const Canvas& canvas, const char* what) {
  cairo_t* cr = cairo_create(surface);
  Paint(cr, canvas);
  const cairo_status_t drawn = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t finished = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  DFC_RETURN_IF_ERROR(CairoStatus(drawn, what));
  return CairoStatus(finished, what);
}

// An opaque RGB24 surface of the canvas; the caller destroys it.
cairo_surface_t* RasterSurface(const Canvas& canvas) {
  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, canvas.width(), canvas.height());
  cairo_t* cr = cairo_create(surface);
  Paint(cr, canvas);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  return surface;
}

}  // namespace

Image RasterizeCanvas(const Canvas& canvas) {
  cairo_surface_t* surface = RasterSurface(canvas);
  Image image(canvas.width(), canvas.height());
  const unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  for (int y = 0; y < image.height; ++y) {
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<std::size_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const std::uint32_t p = row[x];  // 0x00RRGGBB in native byte order
      image.Set(x, y,
                {static_cast<std::uint8_t>(p >> 16), static_cast<std::uint8_t>(p >> 8),
                 static_cast<std::uint8_t>(p)});
    }
  }
  cairo_surface_destroy(surface);
  return image;
}

StatusOr<std::string> RenderPng(const Canvas& canvas) {
  cairo_surface_t* surface = RasterSurface(canvas);
  std::string out;
  const cairo_status_t drawn = cairo_surface_status(surface);
  const cairo_status_t written = drawn == CAIRO_STATUS_SUCCESS
                                     ? cairo_surface_write_to_png_stream(surface, AppendBytes, &out)
                                     : drawn;
  cairo_surface_destroy(surface);
  DFC_RETURN_IF_ERROR(CairoStatus(written, "PNG"));
  return out;
}

StatusOr<std::string> RenderSvg(const Canvas& canvas) {
  std::string out;
  cairo_surface_t* surface =
      cairo_svg_surface_create_for_stream(AppendBytes, &out, canvas.width(), canvas.height());
  cairo_svg_surface_restrict_to_version(surface, CAIRO_SVG_VERSION_1_1);
  // Sized in px, as the canvas is: a browser shows it at the PNG's size.
  cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PX);
  DFC_RETURN_IF_ERROR(PaintVector(surface, canvas, "SVG"));
  return out;
}

StatusOr<std::string> RenderPdf(const Canvas& canvas) {
  std::string out;
  cairo_surface_t* surface =
      cairo_pdf_surface_create_for_stream(AppendBytes, &out, canvas.width(), canvas.height());
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "dfc");
  DFC_RETURN_IF_ERROR(PaintVector(surface, canvas, "PDF"));
  return out;
}

}  // namespace dfc::plot
