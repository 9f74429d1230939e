// common/plot/render.h and text.h: the cairo painter checked by the colours of chosen pixels of
// PNG files it wrote and DecodePng read back (rectangle interiors, thick-line rows, round joins
// and caps, clipping, alpha, circles), by the text it sets (DejaVu Sans glyphs with anti-aliased
// edges, not the empty boxes of a missing font), and by the structure of its PNG, SVG and PDF
// files.
#include "common/plot/render.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "common/plot/canvas.h"
#include "common/plot/color.h"
#include "common/plot/figure.h"
#include "common/plot/image.h"
#include "common/plot/text.h"

namespace dfc::plot {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr Rgb kRed{220, 20, 30};
constexpr Rgb kBlue{20, 40, 200};

std::uint32_t ReadU32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<std::uint8_t>(s[at + i]);
  return v;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The canvas as SaveFigure writes it to a PNG file, read back.
Image RoundTrip(const Canvas& canvas) {
  const fs::path path =
      fs::temp_directory_path() / ("dfc_render_test_" + std::to_string(::getpid()) + ".png");
  const Status s = SaveFigure(canvas, path.string());
  EXPECT_TRUE(s.ok()) << s.message();
  const StatusOr<Image> png = DecodePng(ReadFile(path));
  fs::remove(path);
  EXPECT_TRUE(png.ok()) << png.status().message();
  if (!png.ok()) return Image(canvas.width(), canvas.height(), kBlack);
  EXPECT_EQ(png->width, canvas.width());
  EXPECT_EQ(png->height, canvas.height());
  return *png;
}

// --- files ---

TEST(RenderTest, PngIsEightBitRgbOfTheCanvasSizeWithTheRasterisedPixels) {
  Canvas canvas(7, 3);
  canvas.FillRect({0, 0, 1, 1}, kRed);
  canvas.FillRect({6, 2, 1, 1}, kBlue);
  const StatusOr<std::string> png = RenderPng(canvas);
  ASSERT_TRUE(png.ok()) << png.status().message();
  ASSERT_GT(png->size(), 33u);
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png->substr(12, 4), "IHDR");
  EXPECT_EQ(ReadU32(*png, 16), 7u);
  EXPECT_EQ(ReadU32(*png, 20), 3u);
  EXPECT_EQ(png->substr(24, 2), std::string("\x08\x02", 2));  // 8-bit, colour type 2 (RGB)

  const StatusOr<Image> decoded = DecodePng(*png);
  ASSERT_TRUE(decoded.ok()) << decoded.status().message();
  const Image raster = RasterizeCanvas(canvas);
  EXPECT_EQ(decoded->rgb, raster.rgb);
  EXPECT_EQ(raster.At(0, 0), kRed);
  EXPECT_EQ(raster.At(6, 2), kBlue);
  EXPECT_EQ(raster.At(3, 1), kWhite);
}

TEST(RenderTest, DecodePngRefusesBytesThatAreNoPng) {
  const StatusOr<Image> bad = DecodePng("GIF89a not a png");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("not a readable PNG"));
}

TEST(RenderTest, SvgIsOnePxSizedDocumentWithTheShapesAndClips) {
  Canvas canvas(120, 80);
  canvas.SetClip({5, 5, 40, 40});
  canvas.FillRect({10, 10, 60, 4}, kRed, 0.5f);  // sticks out of the clip on the right
  canvas.ClearClip();
  canvas.Polyline({{0, 0}, {10, 5}, {20, 0}}, kBlue, 2, 1.0f, /*dash=*/4);
  canvas.Text({10, 10}, "a<b & c", 12, Anchor::kMiddle, kBlack, /*vertical=*/true);
  const StatusOr<std::string> svg = RenderSvg(canvas);
  ASSERT_TRUE(svg.ok()) << svg.status().message();

  EXPECT_TRUE(svg->starts_with("<?xml version=\"1.0\""));
  EXPECT_THAT(*svg, HasSubstr("width=\"120px\" height=\"80px\" viewBox=\"0 0 120 80\""));
  EXPECT_THAT(*svg, HasSubstr("<clipPath id=\"clip1\">"));
  EXPECT_THAT(*svg, HasSubstr("clip-path=\"url(#clip1)\""));
  EXPECT_THAT(*svg, HasSubstr("fill-opacity:0.5"));
  EXPECT_THAT(*svg, HasSubstr("stroke-dasharray:4"));
  EXPECT_THAT(*svg, HasSubstr("stroke-linejoin:round"));
  // Text is glyph outlines: "a<b & c" uses six distinct glyphs (the space one of them), placed
  // seven times.
  EXPECT_THAT(*svg, HasSubstr("<symbol overflow=\"visible\" id=\"glyph0-6\">"));
  EXPECT_THAT(*svg, Not(HasSubstr("id=\"glyph0-7\"")));
  std::size_t uses = 0;
  for (std::size_t at = svg->find("<use xlink:href=\"#glyph"); at != std::string::npos;
       at = svg->find("<use xlink:href=\"#glyph", at + 1)) {
    ++uses;
  }
  EXPECT_EQ(uses, 7u);
  EXPECT_THAT(*svg, Not(HasSubstr("a<b")));
  EXPECT_TRUE(svg->ends_with("</svg>\n"));
}

TEST(RenderTest, PdfIsOnePageOfTheCanvasSizeInPoints) {
  Canvas canvas(300, 200);
  canvas.Text({10, 50}, "return", 12);
  const StatusOr<std::string> pdf = RenderPdf(canvas);
  ASSERT_TRUE(pdf.ok()) << pdf.status().message();
  EXPECT_TRUE(pdf->starts_with("%PDF-"));
  EXPECT_THAT(*pdf, HasSubstr("/MediaBox [ 0 0 300 200 ]"));
  EXPECT_THAT(*pdf, HasSubstr("DejaVuSans"));  // the embedded font subset
  EXPECT_TRUE(pdf->ends_with("%%EOF\n"));
}

// --- the painter ---

TEST(RenderTest, FilledRectangleHasItsColourInsideAndBackgroundIsWhite) {
  Canvas canvas(100, 80);
  canvas.FillRect({10, 20, 30, 15}, kRed);  // pixels x 10..39, y 20..34
  const Image png = RoundTrip(canvas);

  EXPECT_EQ(png.At(25, 27), kRed);
  EXPECT_EQ(png.At(10, 20), kRed);  // corners on whole pixels are fully covered
  EXPECT_EQ(png.At(39, 34), kRed);
  EXPECT_EQ(png.At(9, 20), kWhite);
  EXPECT_EQ(png.At(40, 27), kWhite);
  EXPECT_EQ(png.At(25, 35), kWhite);
  EXPECT_EQ(png.At(0, 0), kWhite);
  EXPECT_EQ(png.At(99, 79), kWhite);
}

TEST(RenderTest, ThickHorizontalLineCoversItsRowsAndNoOthers) {
  Canvas canvas(100, 100);
  // Width 6 around y = 50: the stroke spans y 47..53, pixel rows 47..52.
  canvas.Segment({20, 50}, {80, 50}, kBlue, /*width=*/6);
  const Image png = RoundTrip(canvas);

  for (int y = 47; y <= 52; ++y) EXPECT_EQ(png.At(50, y), kBlue) << "row " << y;
  EXPECT_EQ(png.At(50, 46), kWhite);
  EXPECT_EQ(png.At(50, 53), kWhite);
  // Round caps: pixel 18 lies within the 3 px cap around the end at x = 20, pixel 15 does not.
  EXPECT_EQ(png.At(18, 50), kBlue);
  EXPECT_EQ(png.At(15, 50), kWhite);
}

TEST(RenderTest, PolylineCornersAreRoundJoins) {
  Canvas canvas(100, 100);
  canvas.Polyline({{20, 20}, {60, 20}, {60, 60}}, kBlue, /*width=*/8);
  const Image png = RoundTrip(canvas);

  // Pixel (62, 18) is outside both butt-ended legs but within 4 px of the corner: the join.
  EXPECT_EQ(png.At(62, 18), kBlue);
  EXPECT_EQ(png.At(40, 20), kBlue);
  EXPECT_EQ(png.At(60, 40), kBlue);
  EXPECT_EQ(png.At(40, 40), kWhite);  // inside the L, away from both legs
}

TEST(RenderTest, TranslucentPolylineIsNotDarkerWhereItOverlapsItself) {
  Canvas there_and_back(100, 100), once(100, 100);
  there_and_back.Polyline({{10, 50}, {90, 50}, {10, 50}}, kBlue, 4, /*alpha=*/0.5f);
  once.Segment({10, 50}, {90, 50}, kBlue, 4, /*alpha=*/0.5f);
  const Image a = RoundTrip(there_and_back);
  const Image b = RoundTrip(once);

  EXPECT_EQ(a.At(50, 50), b.At(50, 50));
  EXPECT_NE(a.At(50, 50), kBlue);  // half-blended, not solid
  EXPECT_NE(a.At(50, 50), kWhite);
}

TEST(RenderTest, AlphaBlendsOverTheBackground) {
  Canvas canvas(10, 10);
  canvas.FillRect({0, 0, 10, 10}, kBlack, /*alpha=*/0.5f);
  const Image png = RoundTrip(canvas);
  const Rgb c = png.At(5, 5);
  EXPECT_NEAR(c.r, 127.5, 1.0);
  EXPECT_EQ(c.r, c.g);
  EXPECT_EQ(c.g, c.b);
}

TEST(RenderTest, ClipKeepsLaterShapesInsideAndEndsWithClearClip) {
  Canvas canvas(100, 100);
  canvas.SetClip({0, 0, 50, 100});
  canvas.FillRect({0, 0, 100, 50}, kRed);
  canvas.ClearClip();
  canvas.FillRect({0, 50, 100, 50}, kBlue);
  const Image png = RoundTrip(canvas);

  EXPECT_EQ(png.At(25, 25), kRed);
  EXPECT_EQ(png.At(75, 25), kWhite);
  EXPECT_EQ(png.At(75, 75), kBlue);
}

TEST(RenderTest, FilledAndStrokedCircles) {
  Canvas canvas(100, 100);
  canvas.FillCircle({25, 25}, 10, kRed);
  canvas.StrokeCircle({75, 75}, 10, kBlue, /*width=*/3);
  const Image png = RoundTrip(canvas);

  EXPECT_EQ(png.At(25, 25), kRed);
  EXPECT_EQ(png.At(25, 37), kWhite);
  EXPECT_EQ(png.At(85, 75), kBlue);   // on the ring
  EXPECT_EQ(png.At(75, 75), kWhite);  // the hollow centre
}

TEST(RenderTest, PolygonFillsItsInsideOnceEvenWhereItFolds) {
  Canvas canvas(100, 100);
  canvas.FillPolygon({{10, 10}, {90, 10}, {10, 90}}, kRed);  // the triangle below the diagonal
  const Image tri = RoundTrip(canvas);
  EXPECT_EQ(tri.At(20, 20), kRed);
  EXPECT_EQ(tri.At(70, 70), kWhite);  // beyond the hypotenuse
  EXPECT_EQ(tri.At(5, 50), kWhite);

  // The same square outlined twice (one polygon) and once: the same translucent colour.
  Canvas twice(40, 40), once(40, 40);
  twice.FillPolygon({{0, 0}, {40, 0}, {40, 40}, {0, 40}, {0, 0}, {40, 0}, {40, 40}, {0, 40}}, kBlue,
                    0.5f);
  once.FillPolygon({{0, 0}, {40, 0}, {40, 40}, {0, 40}}, kBlue, 0.5f);
  EXPECT_EQ(RoundTrip(twice).At(20, 20), RoundTrip(once).At(20, 20));
  EXPECT_NE(RoundTrip(once).At(20, 20), kBlue);
}

// --- text ---

struct Ink {
  int dark = 0;     // pixels of (almost) the text colour
  int partial = 0;  // anti-aliased edge pixels, between text colour and white
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30, y1 = -1;  // bounding box of all ink
};

Ink InkOf(const Image& img) {
  Ink ink;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const int v = img.At(x, y).r;  // black text on white: grey levels
      if (v == 255) continue;
      (v < 40 ? ink.dark : ink.partial)++;
      ink.x0 = std::min(ink.x0, x);
      ink.x1 = std::max(ink.x1, x);
      ink.y0 = std::min(ink.y0, y);
      ink.y1 = std::max(ink.y1, y);
    }
  }
  return ink;
}

Image TextImage(const std::string& text, double size, bool vertical = false) {
  Canvas canvas(200, 200);
  canvas.Text({100, 100}, text, size, Anchor::kStart, kBlack, vertical);
  return RasterizeCanvas(canvas);
}

TEST(TextTest, GlyphsAreAntiAliasedOnTheBaselineAndAsWideAsMeasured) {
  const Ink ink = InkOf(TextImage("Return", 20));
  EXPECT_GT(ink.dark, 40);
  EXPECT_GT(ink.partial, 20);  // grey edge pixels: anti-aliased, not a bitmap font
  EXPECT_LE(ink.y1, 100);      // no descender in "Return": nothing below the baseline
  EXPECT_NEAR(ink.y0, 100 - 0.73 * 20, 2.0);  // DejaVu's cap height, 0.73 em
  EXPECT_NEAR(ink.x1 + 1 - ink.x0, TextWidth("Return", 20), 3.0);
}

TEST(TextTest, DistinctLettersDrawDistinctShapesNotEmptyBoxes) {
  // A missing font draws every letter as the same hollow box; real glyphs differ: "l" is one
  // thin stroke, "o" a ring, "m" a wide letter.
  const Ink l = InkOf(TextImage("l", 40)), o = InkOf(TextImage("o", 40)),
            m = InkOf(TextImage("m", 40));
  EXPECT_LT(l.x1 - l.x0, 8);
  EXPECT_GT(o.x1 - o.x0, 15);
  EXPECT_GT(m.x1 - m.x0, o.x1 - o.x0 + 5);
  EXPECT_LT(o.y0, 100 - 20);  // an "o" is x-height tall, an "l" ascender tall
  EXPECT_LT(l.y0, o.y0 - 5);
}

TEST(TextTest, VerticalTextReadsBottomToTopLeftOfItsBaseline) {
  const Ink ink = InkOf(TextImage("Return", 20, /*vertical=*/true));
  EXPECT_LE(ink.x1, 100);  // the glyphs stand left of the (now vertical) baseline
  EXPECT_LE(ink.y1, 100);  // and run upwards from the anchor
  EXPECT_NEAR(ink.y1 + 1 - ink.y0, TextWidth("Return", 20), 3.0);
}

TEST(TextTest, WidthsAreDejaVuSansAdvances) {
  // DejaVu Sans advances (units of 2048 per em): "M" 1767, "i" 569; the proportional font
  // makes "MMMM" far wider than "iiii", which a monospaced fallback would not.
  EXPECT_NEAR(TextWidth("M", 100), 100 * 1767 / 2048.0, 0.5);
  EXPECT_NEAR(TextWidth("iiii", 100), 4 * 100 * 569 / 2048.0, 1.0);
  EXPECT_NEAR(TextWidth("return", 24), 2 * TextWidth("return", 12), 1e-6);
  EXPECT_EQ(TextWidth("", 12), 0.0);
}

}  // namespace
}  // namespace dfc::plot
