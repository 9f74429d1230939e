// common/plot: the PNG encoder checked by decoding its files independently (every chunk's CRC with
// zlib's crc32, IDAT inflated with zlib's uncompress), the rasteriser by the colours of chosen
// pixels (rectangle interiors, thick-line rows, round joins, clipping, alpha, glyphs), the SVG
// writer by its elements and escaping, and the figure layer by its tick numbers, its data->pixel
// map, the pixels of a rendered line, and SaveFigure's files and errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "common/plot/canvas.h"
#include "common/plot/color.h"
#include "common/plot/figure.h"
#include "common/plot/font.h"
#include "common/plot/png.h"
#include "common/plot/raster.h"
#include "common/plot/svg.h"
#include "common/plot/ticks.h"

namespace dfc::plot {
namespace {

namespace fs = std::filesystem;
using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::Pointwise;

constexpr Rgb kRed{220, 20, 30};
constexpr Rgb kBlue{20, 40, 200};

// A PNG decoded by the test's own reader, which accepts only what the encoder promises.
struct DecodedPng {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  std::vector<std::string> chunk_types;  // in file order

  Rgb At(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

std::uint32_t ReadU32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<std::uint8_t>(s[at + i]);
  return v;
}

// Signature, chunks with their CRCs (zlib's crc32 over type + data), IHDR = 8-bit RGB, IDAT
// inflated by zlib's uncompress to exactly height rows of filter byte 0 + width * 3 bytes.
::testing::AssertionResult DecodePng(const std::string& png, DecodedPng* out) {
  if (png.size() < 8 || png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0) {
    return ::testing::AssertionFailure() << "no PNG signature";
  }
  std::string idat, ihdr;
  std::size_t at = 8;
  while (at < png.size()) {
    if (png.size() - at < 12) return ::testing::AssertionFailure() << "truncated chunk at " << at;
    const std::uint32_t length = ReadU32(png, at);
    if (png.size() - at - 12 < length) return ::testing::AssertionFailure() << "chunk overruns";
    const std::string type = png.substr(at + 4, 4);
    const std::string data = png.substr(at + 8, length);
    const std::string typed = png.substr(at + 4, 4 + length);
    const uLong crc =
        crc32(0L, reinterpret_cast<const Bytef*>(typed.data()), static_cast<uInt>(typed.size()));
    if (crc != ReadU32(png, at + 8 + length)) {
      return ::testing::AssertionFailure() << "bad CRC in chunk " << type;
    }
    out->chunk_types.push_back(type);
    if (type == "IHDR") ihdr = data;
    if (type == "IDAT") idat += data;
    at += 12 + length;
  }
  if (out->chunk_types.empty() || out->chunk_types.front() != "IHDR" ||
      out->chunk_types.back() != "IEND") {
    return ::testing::AssertionFailure() << "chunks must run IHDR ... IEND";
  }
  if (ihdr.size() != 13) return ::testing::AssertionFailure() << "IHDR has " << ihdr.size();
  out->width = static_cast<int>(ReadU32(ihdr, 0));
  out->height = static_cast<int>(ReadU32(ihdr, 4));
  if (ihdr.substr(8) != std::string("\x08\x02\x00\x00\x00", 5)) {
    return ::testing::AssertionFailure() << "IHDR is not 8-bit RGB, deflate, no interlace";
  }
  const std::size_t row = static_cast<std::size_t>(out->width) * 3 + 1;
  std::string raw(row * out->height + 1, '\0');  // one spare byte: more data would be an error
  uLongf raw_size = raw.size();
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_size,
                 reinterpret_cast<const Bytef*>(idat.data()), idat.size()) != Z_OK) {
    return ::testing::AssertionFailure() << "IDAT does not inflate";
  }
  if (raw_size != row * out->height) {
    return ::testing::AssertionFailure() << "IDAT inflates to " << raw_size << " bytes";
  }
  for (int y = 0; y < out->height; ++y) {
    if (raw[y * row] != 0) return ::testing::AssertionFailure() << "row " << y << " filter";
    out->rgb.insert(out->rgb.end(), raw.begin() + y * row + 1, raw.begin() + (y + 1) * row);
  }
  return ::testing::AssertionSuccess();
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A fresh directory per test, removed afterwards.
class PlotFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dfc_plot_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The canvas as our PNG writer writes it to disk, read back by the test's decoder.
  DecodedPng RoundTrip(const Canvas& canvas) {
    const fs::path path = dir_ / "canvas.png";
    const Status s = WritePng(path.string(), RasterizeCanvas(canvas));
    EXPECT_TRUE(s.ok()) << s.message();
    DecodedPng png;
    EXPECT_TRUE(DecodePng(ReadFile(path), &png));
    EXPECT_EQ(png.width, canvas.width());
    EXPECT_EQ(png.height, canvas.height());
    return png;
  }

  std::set<std::string> Listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    return names;
  }

  fs::path dir_;
};

// --- PNG encoder ---

TEST(PngTest, EncodesEveryPixelExactly) {
  Image image(7, 3, kWhite);
  image.Set(0, 0, kRed);
  image.Set(6, 2, kBlue);
  image.Set(3, 1, Rgb{1, 2, 3});
  const StatusOr<std::string> png = EncodePng(image);
  ASSERT_TRUE(png.ok()) << png.status().message();

  DecodedPng decoded;
  ASSERT_TRUE(DecodePng(*png, &decoded));
  EXPECT_THAT(decoded.chunk_types, ElementsAre("IHDR", "IDAT", "IEND"));
  EXPECT_EQ(decoded.width, 7);
  EXPECT_EQ(decoded.height, 3);
  EXPECT_EQ(decoded.rgb, image.rgb);
}

TEST_F(PlotFileTest, WritePngReplacesAnOldFileAndLeavesNoTempFile) {
  const fs::path path = dir_ / "out.png";
  std::ofstream(path) << "old contents";
  ASSERT_TRUE(WritePng(path.string(), Image(4, 4, kRed)).ok());

  DecodedPng png;
  ASSERT_TRUE(DecodePng(ReadFile(path), &png));
  EXPECT_EQ(png.At(3, 3), kRed);
  EXPECT_EQ(Listing(), std::set<std::string>{"out.png"});
}

TEST_F(PlotFileTest, WritePngIntoAMissingDirectoryIsAnError) {
  const std::string path = (dir_ / "no" / "such" / "dir" / "out.png").string();
  const Status s = WritePng(path, Image(2, 2));
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("No such file or directory"));
}

// --- rasteriser ---

TEST_F(PlotFileTest, FilledRectangleHasItsColourInsideAndBackgroundIsWhite) {
  Canvas canvas(100, 80);
  canvas.FillRect({10, 20, 30, 15}, kRed);  // pixels x 10..39, y 20..34
  const DecodedPng png = RoundTrip(canvas);

  EXPECT_EQ(png.At(25, 27), kRed);
  EXPECT_EQ(png.At(10, 20), kRed);  // corners on whole pixels are fully covered
  EXPECT_EQ(png.At(39, 34), kRed);
  EXPECT_EQ(png.At(9, 20), kWhite);
  EXPECT_EQ(png.At(40, 27), kWhite);
  EXPECT_EQ(png.At(25, 35), kWhite);
  EXPECT_EQ(png.At(0, 0), kWhite);
  EXPECT_EQ(png.At(99, 79), kWhite);
}

TEST_F(PlotFileTest, ThickHorizontalLineCoversItsRowsAndNoOthers) {
  Canvas canvas(100, 100);
  // Width 6 around y = 50: pixel rows 47..52 have their centres within 3 px of the line.
  canvas.Segment({20, 50}, {80, 50}, kBlue, /*width=*/6);
  const DecodedPng png = RoundTrip(canvas);

  for (int y = 47; y <= 52; ++y) EXPECT_EQ(png.At(50, y), kBlue) << "row " << y;
  EXPECT_EQ(png.At(50, 46), kWhite);
  EXPECT_EQ(png.At(50, 53), kWhite);
  EXPECT_EQ(png.At(50, 40), kWhite);
  EXPECT_EQ(png.At(50, 60), kWhite);
  // Round caps: 1.5 px beyond the end is inside the cap, 4.5 px is not.
  EXPECT_EQ(png.At(18, 50), kBlue);
  EXPECT_EQ(png.At(15, 50), kWhite);
}

TEST_F(PlotFileTest, PolylineCornersAreRoundJoins) {
  Canvas canvas(100, 100);
  canvas.Polyline({{20, 20}, {60, 20}, {60, 60}}, kBlue, /*width=*/8);
  const DecodedPng png = RoundTrip(canvas);

  // (62.5, 18.5) is outside both butt-ended segments but 2.9 px from the corner: the join.
  EXPECT_EQ(png.At(62, 18), kBlue);
  EXPECT_EQ(png.At(40, 20), kBlue);
  EXPECT_EQ(png.At(60, 40), kBlue);
  EXPECT_EQ(png.At(40, 40), kWhite);  // inside the L, away from both legs
}

TEST_F(PlotFileTest, TranslucentPolylineIsNotDarkerWhereItOverlapsItself) {
  Canvas there_and_back(100, 100), once(100, 100);
  there_and_back.Polyline({{10, 50}, {90, 50}, {10, 50}}, kBlue, 4, /*alpha=*/0.5f);
  once.Segment({10, 50}, {90, 50}, kBlue, 4, /*alpha=*/0.5f);
  const DecodedPng a = RoundTrip(there_and_back);
  const DecodedPng b = RoundTrip(once);

  EXPECT_EQ(a.At(50, 50), b.At(50, 50));
  EXPECT_NE(a.At(50, 50), kBlue);  // half-blended, not solid
  EXPECT_NE(a.At(50, 50), kWhite);
}

TEST_F(PlotFileTest, AlphaBlendsOverTheBackground) {
  Canvas canvas(10, 10);
  canvas.FillRect({0, 0, 10, 10}, kBlack, /*alpha=*/0.5f);
  const DecodedPng png = RoundTrip(canvas);
  const Rgb c = png.At(5, 5);
  EXPECT_NEAR(c.r, 127.5, 1.0);
  EXPECT_EQ(c.r, c.g);
  EXPECT_EQ(c.g, c.b);
}

TEST_F(PlotFileTest, ClipKeepsLaterShapesInsideAndEndsWithClearClip) {
  Canvas canvas(100, 100);
  canvas.SetClip({0, 0, 50, 100});
  canvas.FillRect({0, 0, 100, 50}, kRed);
  canvas.ClearClip();
  canvas.FillRect({0, 50, 100, 50}, kBlue);
  const DecodedPng png = RoundTrip(canvas);

  EXPECT_EQ(png.At(25, 25), kRed);
  EXPECT_EQ(png.At(75, 25), kWhite);
  EXPECT_EQ(png.At(75, 75), kBlue);
}

TEST_F(PlotFileTest, FilledAndStrokedCircles) {
  Canvas canvas(100, 100);
  canvas.FillCircle({25, 25}, 10, kRed);
  canvas.StrokeCircle({75, 75}, 10, kBlue, /*width=*/3);
  const DecodedPng png = RoundTrip(canvas);

  EXPECT_EQ(png.At(25, 25), kRed);
  EXPECT_EQ(png.At(25, 37), kWhite);
  EXPECT_EQ(png.At(85, 75), kBlue);   // on the ring
  EXPECT_EQ(png.At(75, 75), kWhite);  // the hollow centre
}

TEST_F(PlotFileTest, TextDrawsTheBitmapGlyphs) {
  Canvas canvas(60, 60);
  // '1' at scale 1 (size 10): the top row is the single column 2, the bottom row columns 1..3;
  // the glyph's 7 rows end on the baseline y = 30, so they are pixel rows 23..29.
  canvas.Text({10, 30}, "1", /*size_px=*/10, Anchor::kStart, kBlack);
  // The same glyph turned anticlockwise around (40, 30): rows run along +x, columns along -y.
  canvas.Text({40, 30}, "1", /*size_px=*/10, Anchor::kStart, kBlack, /*vertical=*/true);
  const DecodedPng png = RoundTrip(canvas);

  EXPECT_EQ(png.At(12, 23), kBlack);
  EXPECT_EQ(png.At(11, 23), kWhite);
  for (int x = 11; x <= 13; ++x) EXPECT_EQ(png.At(x, 29), kBlack) << "x " << x;
  EXPECT_EQ(png.At(10, 29), kWhite);
  EXPECT_EQ(png.At(12, 30), kWhite);  // nothing below the baseline

  EXPECT_EQ(png.At(33, 27), kBlack);  // top row, column 2
  for (int y = 26; y <= 28; ++y) EXPECT_EQ(png.At(39, y), kBlack) << "y " << y;
}

TEST(FontTest, ScaleAndWidthFollowTheFontSize) {
  EXPECT_EQ(FontScale(10), 1);
  EXPECT_EQ(FontScale(20), 2);
  EXPECT_EQ(FontScale(1), 1);
  EXPECT_EQ(BitmapTextWidth("11", 20), 2 * (2 * kGlyphAdvance - 1));
  EXPECT_EQ(GlyphCount("\xc3\xa9t\xc3\xa9"), 3);  // "été": one glyph per UTF-8 character
  EXPECT_EQ(Glyph('a'), Glyph('A'));
  EXPECT_EQ(Glyph('~'), Glyph('?'));
}

// --- SVG ---

TEST(SvgTest, HasTheDocumentAndOneElementPerPrimitive) {
  Canvas canvas(120, 80);
  canvas.FillRect({1, 2, 3, 4}, kRed, 0.5f);
  canvas.Polyline({{0, 0}, {10, 5}, {20, 0}}, kBlue, 2, 1.0f, /*dash=*/4);
  canvas.FillCircle({5, 5}, 2, kRed);
  canvas.Text({10, 10}, "a<b & c", 12, Anchor::kMiddle, kBlack, /*vertical=*/true);
  const std::string svg = RenderSvg(canvas);

  EXPECT_TRUE(svg.starts_with("<?xml version=\"1.0\""));
  EXPECT_THAT(svg, HasSubstr("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" "
                             "width=\"120\" height=\"80\" viewBox=\"0 0 120 80\">"));
  EXPECT_THAT(svg, HasSubstr("<rect x=\"1\" y=\"2\" width=\"3\" height=\"4\" fill=\"#dc141e\" "
                             "fill-opacity=\"0.5\"/>"));
  EXPECT_THAT(svg, HasSubstr("<polyline points=\"0,0 10,5 20,0\""));
  EXPECT_THAT(svg, HasSubstr("stroke-linejoin=\"round\""));
  EXPECT_THAT(svg, HasSubstr("stroke-dasharray=\"4\""));
  EXPECT_THAT(svg, HasSubstr("<circle cx=\"5\" cy=\"5\" r=\"2\" fill=\"#dc141e\"/>"));
  EXPECT_THAT(svg, HasSubstr("text-anchor=\"middle\""));
  EXPECT_THAT(svg, HasSubstr("transform=\"rotate(-90 10 10)\""));
  EXPECT_THAT(svg, HasSubstr(">a&lt;b &amp; c</text>"));
  EXPECT_THAT(svg, Not(HasSubstr("a<b")));
  EXPECT_TRUE(svg.ends_with("</svg>\n"));
}

TEST(SvgTest, ClipRectanglesBecomeSharedClipPaths) {
  Canvas canvas(50, 50);
  canvas.SetClip({5, 5, 40, 40});
  canvas.FillRect({0, 0, 50, 50}, kRed);
  canvas.FillCircle({25, 25}, 5, kBlue);
  const std::string svg = RenderSvg(canvas);

  EXPECT_THAT(svg, HasSubstr("<clipPath id=\"clip0\"><rect x=\"5\" y=\"5\" width=\"40\" "
                             "height=\"40\"/></clipPath>"));
  EXPECT_THAT(svg, Not(HasSubstr("clip1")));
  EXPECT_THAT(svg, HasSubstr("fill=\"#dc141e\" clip-path=\"url(#clip0)\"/>"));
  EXPECT_THAT(svg, HasSubstr("fill=\"#1428c8\" clip-path=\"url(#clip0)\"/>"));
}

TEST(SvgTest, XmlEscapeCoversTheFiveEntities) {
  EXPECT_EQ(XmlEscape("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&apos;&lt;/a&gt;");
}

// --- colours ---

TEST(ColorTest, PaletteHasDistinctColoursAndWraps) {
  std::set<std::string> hex;
  for (int i = 0; i < kPaletteSize; ++i) hex.insert(HexColor(PaletteColor(i)));
  EXPECT_EQ(hex.size(), static_cast<std::size_t>(kPaletteSize));
  EXPECT_EQ(PaletteColor(kPaletteSize), PaletteColor(0));
  EXPECT_EQ(PaletteColor(-1), PaletteColor(kPaletteSize - 1));
  EXPECT_EQ(HexColor({255, 0, 16}), "#ff0010");
}

// --- ticks ---

TEST(TicksTest, StepsAreOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(NiceStep(1, 5), 0.2);
  EXPECT_DOUBLE_EQ(NiceStep(100, 6), 20);
  EXPECT_DOUBLE_EQ(NiceStep(7, 7), 1);
  EXPECT_DOUBLE_EQ(NiceStep(0.03, 6), 0.005);
  EXPECT_DOUBLE_EQ(NiceStep(1e6, 6), 2e5);
  EXPECT_DOUBLE_EQ(NiceStep(15.9, 6), 5);
}

TEST(TicksTest, TicksAreTheStepMultiplesInsideTheRange) {
  EXPECT_THAT(NiceTicks(0, 1, 5), Pointwise(DoubleNear(1e-12), {0.0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_THAT(NiceTicks(-3.7, 12.2, 6), ElementsAre(0.0, 5.0, 10.0));
  EXPECT_THAT(NiceTicks(-0.25, 5.25, 6), ElementsAre(0.0, 1.0, 2.0, 3.0, 4.0, 5.0));
  EXPECT_THAT(NiceTicks(0.1, 0.35, 5),
              Pointwise(DoubleNear(1e-12), {0.1, 0.15, 0.2, 0.25, 0.3, 0.35}));
  EXPECT_THAT(NiceTicks(-110, -90, 4), ElementsAre(-110.0, -105.0, -100.0, -95.0, -90.0));
}

TEST(TicksTest, LabelsHaveTheDecimalsTheStepNeeds) {
  EXPECT_EQ(FormatTick(0.15, 0.05), "0.15");
  EXPECT_EQ(FormatTick(0.1 + 0.2, 0.1), "0.3");
  EXPECT_EQ(FormatTick(-0.0, 1), "0");
  EXPECT_EQ(FormatTick(1e-17, 0.2), "0.0");
  EXPECT_EQ(FormatTick(-1e-17, 0.2), "0.0");
  EXPECT_EQ(FormatTick(-40, 20), "-40");
  EXPECT_EQ(FormatTick(200000, 100000), "200000");
  EXPECT_EQ(FormatTick(2e-5, 1e-5), "2e-05");
  EXPECT_EQ(FormatTick(1.5e7, 5e6), "1.5e+07");
}

// --- figure ---

TEST(FigureTest, TransformMapsRangeEndsToPlotAreaEdges) {
  Figure figure;
  figure.SetXRange(-2, 3);
  figure.SetYRange(10, 20);
  const DataTransform t = figure.Transform();
  const PixelRect a = figure.PlotArea();

  EXPECT_DOUBLE_EQ(t.PixelX(-2), a.x);
  EXPECT_DOUBLE_EQ(t.PixelX(3), a.x + a.width);
  EXPECT_DOUBLE_EQ(t.PixelY(10), a.y + a.height);  // y up: the low end is the bottom edge
  EXPECT_DOUBLE_EQ(t.PixelY(20), a.y);
  EXPECT_DOUBLE_EQ(t.PixelX(0.5), a.x + a.width / 2);

  const PixelRect r = t.ToPixelRect(3, 20, -2, 10);  // corners in either order
  EXPECT_DOUBLE_EQ(r.x, a.x);
  EXPECT_DOUBLE_EQ(r.y, a.y);
  EXPECT_DOUBLE_EQ(r.width, a.width);
  EXPECT_DOUBLE_EQ(r.height, a.height);
}

TEST(FigureTest, AutoRangesPadTheDataAndHistogramsStandOnZero) {
  Figure lines;
  lines.Line({0, 5, 10}, {0, 2, std::numeric_limits<double>::quiet_NaN()}, kRed);
  lines.Line({0, 10}, {0, 5}, kBlue);
  DataTransform t = lines.Transform();
  EXPECT_DOUBLE_EQ(t.x_lo(), -0.5);
  EXPECT_DOUBLE_EQ(t.x_hi(), 10.5);
  EXPECT_DOUBLE_EQ(t.y_lo(), -0.25);
  EXPECT_DOUBLE_EQ(t.y_hi(), 5.25);

  Figure hist;
  hist.Histogram({1, 2, 2, 3}, /*bins=*/2, kRed);  // bins [1, 2), [2, 3]: counts 1, 3
  t = hist.Transform();
  EXPECT_DOUBLE_EQ(t.y_lo(), 0);
  EXPECT_DOUBLE_EQ(t.y_hi(), 3.15);
  EXPECT_DOUBLE_EQ(t.x_lo(), 0.9);
  EXPECT_DOUBLE_EQ(t.x_hi(), 3.1);

  Figure empty;
  t = empty.Transform();
  EXPECT_DOUBLE_EQ(t.x_lo(), 0);
  EXPECT_DOUBLE_EQ(t.x_hi(), 1);
}

TEST(FigureTest, EqualAspectGivesBothAxesTheSameUnitsPerPixel) {
  Figure figure(FigureOptions{.equal_aspect = true});
  figure.Rect(0, 0, 10, 10, kBlack);
  const DataTransform t = figure.Transform();
  const PixelRect a = figure.PlotArea();
  EXPECT_NEAR((t.x_hi() - t.x_lo()) / a.width, (t.y_hi() - t.y_lo()) / a.height, 1e-12);
  EXPECT_LE(t.x_lo(), -0.5);  // the data still fits
  EXPECT_GE(t.x_hi(), 10.5);
  EXPECT_DOUBLE_EQ(t.y_lo(), -0.5);
  EXPECT_DOUBLE_EQ(t.y_hi(), 10.5);
}

TEST(FigureTest, BinCountsCountTheUpperEdgeAndSkipTheRest) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(BinCounts({0, 0.5, 1, 2, nan, 3, -1}, 2, 0, 2), ElementsAre(2, 2));
  EXPECT_THAT(BinCounts({}, 3, 0, 1), ElementsAre(0, 0, 0));
}

TEST(FigureTest, RenderedLineShowsInTheRasterAndBreaksAtNaN) {
  Figure figure;
  figure.SetXRange(0, 4);
  figure.SetYRange(0, 4);
  figure.Line({0, 1, 2, 3, 4}, {0, 1, std::numeric_limits<double>::quiet_NaN(), 3, 4}, kRed,
              "curve", /*width=*/3);
  const DataTransform t = figure.Transform();
  const Image image = RasterizeCanvas(figure.Render());

  auto pixel = [&](double x, double y) {
    const Point p = t.ToPixel(x, y);
    return image.At(static_cast<int>(p.x), static_cast<int>(p.y));
  };
  EXPECT_EQ(pixel(0.5, 0.5), kRed);
  EXPECT_EQ(pixel(3.5, 3.5), kRed);
  EXPECT_EQ(pixel(1.5, 1.5), kWhite);  // the gap left by the NaN
  EXPECT_EQ(pixel(3.5, 1.5), kWhite);  // off the line (and off the grid)
}

TEST(FigureTest, SvgHasTicksLabelsLegendAndMarker) {
  Figure figure;
  figure.SetTitle("returns <online>");
  figure.SetXLabel("steps");
  figure.SetYLabel("return");
  figure.SetXRange(0, 1);
  figure.SetYRange(0, 100);
  figure.Line({0, 1}, {0, 100}, PaletteColor(0), "DFC & FQL");
  figure.Scatter({0.5}, {50}, PaletteColor(1), "samples");
  figure.VerticalMarker(0.5, "online");
  const std::string svg = RenderSvg(figure.Render());

  EXPECT_THAT(svg, HasSubstr(">returns &lt;online&gt;</text>"));
  EXPECT_THAT(svg, HasSubstr(">steps</text>"));
  EXPECT_THAT(svg, HasSubstr(">return</text>"));
  EXPECT_THAT(svg, HasSubstr(">DFC &amp; FQL</text>"));  // the legend
  EXPECT_THAT(svg, HasSubstr(">samples</text>"));
  EXPECT_THAT(svg, HasSubstr(">online</text>"));
  EXPECT_THAT(svg, HasSubstr("stroke-dasharray"));
  for (const char* tick :
       {">0.0</text>", ">0.2</text>", ">1.0</text>", ">0</text>", ">20</text>", ">100</text>"}) {
    EXPECT_THAT(svg, HasSubstr(tick));
  }
}

TEST(FigureTest, AdjacentBarsShareTheirEdgePixelWithoutASeam) {
  Figure figure;
  figure.SetXRange(-0.1, 1.0);  // puts the bars' shared edge at x = 457.8 px
  figure.SetYRange(0, 1);
  figure.Histogram({0, 1}, /*bins=*/2, kRed, "", /*alpha=*/1.0f);  // bars [0, 0.5], [0.5, 1]
  const DataTransform t = figure.Transform();
  const Image image = RasterizeCanvas(figure.Render());

  const int edge = static_cast<int>(t.PixelX(0.5));
  const int y = static_cast<int>(t.PixelY(0.3));
  for (int x = edge - 1; x <= edge + 1; ++x) EXPECT_EQ(image.At(x, y), kRed) << "x " << x;
}

TEST(FigureTest, CustomDrawingGetsTheFinalTransformAndIsClipped) {
  Figure figure;
  figure.SetXRange(0, 10);
  figure.SetYRange(0, 10);
  double seen_x_hi = 0;
  figure.Custom([&](Canvas& canvas, const DataTransform& t) {
    seen_x_hi = t.x_hi();
    canvas.FillRect(t.ToPixelRect(2, 2, 4, 4), kBlue);
    canvas.FillRect(t.ToPixelRect(-1, 5, -0.1, 6), kRed);  // in the left margin
  });
  const DataTransform t = figure.Transform();
  const Image image = RasterizeCanvas(figure.Render());

  EXPECT_EQ(seen_x_hi, 10);
  const Point inside = t.ToPixel(3, 3);
  EXPECT_EQ(image.At(static_cast<int>(inside.x), static_cast<int>(inside.y)), kBlue);
  const Point outside = t.ToPixel(-0.5, 5.5);
  EXPECT_EQ(image.At(static_cast<int>(outside.x), static_cast<int>(outside.y)), kWhite);
}

// The legend's background: the one translucent white rectangle a figure draws.
std::optional<PixelRect> LegendBox(const Canvas& canvas) {
  for (const DrawItem& item : canvas.items()) {
    const auto* r = std::get_if<RectShape>(&item.shape);
    if (r != nullptr && r->fill == kWhite && r->alpha < 1.0f) return r->rect;
  }
  return std::nullopt;
}

TEST(FigureTest, BestLegendPositionAvoidsTheData) {
  Figure rising;  // bottom-left to top-right: the top-left corner is free
  rising.Line({0, 10}, {0, 10}, kRed, "rising");
  std::optional<PixelRect> box = LegendBox(rising.Render());
  ASSERT_TRUE(box.has_value());
  EXPECT_LT(box->x, rising.PlotArea().x + 20);
  EXPECT_LT(box->y, rising.PlotArea().y + 20);

  Figure falling;  // top-left to bottom-right: the top-right corner is free
  falling.Line({0, 10}, {10, 0}, kRed, "falling");
  box = LegendBox(falling.Render());
  ASSERT_TRUE(box.has_value());
  EXPECT_GT(box->x, falling.PlotArea().x + falling.PlotArea().width / 2);
  EXPECT_LT(box->y, falling.PlotArea().y + 20);

  Figure unlabelled;
  unlabelled.Line({0, 1}, {0, 1}, kRed);
  EXPECT_FALSE(LegendBox(unlabelled.Render()).has_value());
}

TEST_F(PlotFileTest, SaveFigurePicksTheFormatByExtension) {
  Figure figure;
  figure.Histogram({1, 2, 2, 3, 3, 3}, 3, PaletteColor(2), "returns");
  ASSERT_TRUE(figure.Save((dir_ / "h.png").string()).ok());
  ASSERT_TRUE(SaveFigure(figure.Render(), (dir_ / "h.SVG").string()).ok());

  DecodedPng png;
  ASSERT_TRUE(DecodePng(ReadFile(dir_ / "h.png"), &png));
  EXPECT_EQ(png.width, 800);
  EXPECT_EQ(png.height, 500);
  EXPECT_TRUE(ReadFile(dir_ / "h.SVG").starts_with("<?xml"));
  EXPECT_EQ(Listing(), (std::set<std::string>{"h.SVG", "h.png"}));
}

TEST_F(PlotFileTest, SaveFigureRefusesAnUnknownExtension) {
  const Canvas canvas(10, 10);
  const std::string path = (dir_ / "plot.jpg").string();
  const Status s = SaveFigure(canvas, path);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("\".jpg\""));
  EXPECT_THAT(s.message(), HasSubstr(".svg"));
  EXPECT_THAT(s.message(), HasSubstr(".png"));
  EXPECT_THAT(SaveFigure(canvas, (dir_ / "plot").string()).message(), HasSubstr("no extension"));
  EXPECT_TRUE(Listing().empty());
}

TEST_F(PlotFileTest, SaveFigureIntoAMissingDirectoryIsAnError) {
  const std::string path = (dir_ / "missing" / "plot.svg").string();
  const Status s = SaveFigure(Canvas(10, 10), path);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr(path));
}

}  // namespace
}  // namespace dfc::plot
