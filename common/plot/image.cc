#include "common/plot/image.h"

#include <cairo.h>

#include <cstring>

#include "common/check.h"

namespace dfc::plot {
namespace {

struct ReadCursor {
  const std::string* bytes;
  std::size_t at = 0;
};

cairo_status_t ReadBytes(void* closure, unsigned char* data, unsigned int length) {
  auto* c = static_cast<ReadCursor*>(closure);
  if (c->bytes->size() - c->at < length) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(data, c->bytes->data() + c->at, length);
  c->at += length;
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  DFC_CHECK(w >= 0 && h >= 0) << "image size " << w << "x" << h;
  rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

Rgb Image::At(int x, int y) const {
  DFC_CHECK(x >= 0 && x < width && y >= 0 && y < height) << "pixel " << x << "," << y;
  const std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  return {p[0], p[1], p[2]};
}

void Image::Set(int x, int y, Rgb c) {
  DFC_CHECK(x >= 0 && x < width && y >= 0 && y < height) << "pixel " << x << "," << y;
  std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

StatusOr<Image> DecodePng(const std::string& png) {
  ReadCursor cursor{&png};
  cairo_surface_t* read = cairo_image_surface_create_from_png_stream(ReadBytes, &cursor);
  if (cairo_surface_status(read) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(read));
    cairo_surface_destroy(read);
    return Status::Error("not a readable PNG (" + std::to_string(png.size()) + " bytes): " + why);
  }
  const int w = cairo_image_surface_get_width(read), h = cairo_image_surface_get_height(read);
  // Composite onto an opaque white RGB24 surface: one pixel layout whatever the PNG held.
  cairo_surface_t* flat = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  cairo_t* cr = cairo_create(flat);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_surface(cr, read, 0, 0);
  cairo_paint(cr);
  cairo_destroy(cr);
  cairo_surface_flush(flat);
  Image image(w, h);
  const unsigned char* data = cairo_image_surface_get_data(flat);
  const int stride = cairo_image_surface_get_stride(flat);
  for (int y = 0; y < h; ++y) {
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<std::size_t>(y) * stride);
    for (int x = 0; x < w; ++x) {
      const std::uint32_t p = row[x];  // 0x00RRGGBB in native byte order
      image.Set(x, y,
                {static_cast<std::uint8_t>(p >> 16), static_cast<std::uint8_t>(p >> 8),
                 static_cast<std::uint8_t>(p)});
    }
  }
  cairo_surface_destroy(flat);
  cairo_surface_destroy(read);
  return image;
}

}  // namespace dfc::plot
