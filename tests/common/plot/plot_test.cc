// common/plot: the palette, tick numbers, the figure layer (its data->pixel map, auto ranges,
// legend placement, the pixels of a rendered line, the text it lays out) and SaveFigure's files
// and errors. The cairo painter itself is tests/common/plot/render_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "common/plot/canvas.h"
#include "common/plot/color.h"
#include "common/plot/figure.h"
#include "common/plot/image.h"
#include "common/plot/render.h"
#include "common/plot/text.h"
#include "common/plot/ticks.h"
#include "common/xml_escape.h"

namespace dfc::plot {
namespace {

namespace fs = std::filesystem;
using ::testing::Contains;
using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::Pointwise;

constexpr Rgb kRed{220, 20, 30};
constexpr Rgb kBlue{20, 40, 200};

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Every text a canvas draws, in painting order.
std::vector<std::string> Texts(const Canvas& canvas) {
  std::vector<std::string> texts;
  for (const DrawItem& item : canvas.items()) {
    if (const auto* t = std::get_if<TextShape>(&item.shape)) texts.push_back(t->text);
  }
  return texts;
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

  std::set<std::string> Listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    return names;
  }

  fs::path dir_;
};

TEST(XmlEscapeTest, CoversTheFiveEntities) {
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

TEST(FigureTest, DrawsTicksLabelsLegendAndMarker) {
  Figure figure;
  figure.SetTitle("returns <online>");
  figure.SetXLabel("steps");
  figure.SetYLabel("return");
  figure.SetXRange(0, 1);
  figure.SetYRange(0, 100);
  figure.Line({0, 1}, {0, 100}, PaletteColor(0), "DFC & FQL");
  figure.Scatter({0.5}, {50}, PaletteColor(1), "samples");
  figure.VerticalMarker(0.5, "online");
  const Canvas canvas = figure.Render();
  const std::vector<std::string> texts = Texts(canvas);

  for (const char* text : {"returns <online>", "steps", "return", "DFC & FQL", "samples", "online",
                           "0.0", "0.2", "1.0", "0", "20", "100"}) {
    EXPECT_THAT(texts, Contains(text));
  }
  // The marker is the one dashed line.
  int dashed = 0;
  for (const DrawItem& item : canvas.items()) {
    const auto* p = std::get_if<PolylineShape>(&item.shape);
    if (p != nullptr && p->dash > 0) ++dashed;
  }
  EXPECT_EQ(dashed, 1);
  // The SVG is cairo's drawing of the same canvas: text as glyph outlines, the marker dashed.
  const StatusOr<std::string> svg = RenderSvg(canvas);
  ASSERT_TRUE(svg.ok()) << svg.status().message();
  EXPECT_THAT(*svg, HasSubstr("<symbol overflow=\"visible\" id=\"glyph"));
  EXPECT_THAT(*svg, HasSubstr("stroke-dasharray"));
}

// The y label is turned to read bottom to top and lies left of the tick labels, inside the figure.
TEST(FigureTest, YLabelIsVerticalAndClearOfTheTickLabels) {
  Figure figure;
  figure.SetYLabel("discounted return");
  figure.SetYRange(-1000, 1000);
  const Canvas canvas = figure.Render();
  std::optional<TextShape> label;
  double tick_left = 1e9;
  for (const DrawItem& item : canvas.items()) {
    const auto* t = std::get_if<TextShape>(&item.shape);
    if (t == nullptr) continue;
    if (t->text == "discounted return") label = *t;
    if (t->text == "-1000") tick_left = t->position.x - TextWidth(t->text, t->size_px);
  }
  ASSERT_TRUE(label.has_value());
  EXPECT_TRUE(label->vertical);
  EXPECT_LT(label->position.x, tick_left);  // the baseline; the glyphs stand left of it
  EXPECT_GT(label->position.x - label->size_px, 0.0);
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
  ASSERT_TRUE(figure.Save((dir_ / "h.pdf").string()).ok());

  const StatusOr<Image> png = DecodePng(ReadFile(dir_ / "h.png"));
  ASSERT_TRUE(png.ok()) << png.status().message();
  EXPECT_EQ(png->width, 800);
  EXPECT_EQ(png->height, 500);
  EXPECT_TRUE(ReadFile(dir_ / "h.SVG").starts_with("<?xml"));
  EXPECT_TRUE(ReadFile(dir_ / "h.pdf").starts_with("%PDF-"));
  EXPECT_EQ(Listing(), (std::set<std::string>{"h.SVG", "h.pdf", "h.png"}));
}

TEST_F(PlotFileTest, SaveFigureReplacesAnOldFileAndLeavesNoTempFile) {
  const fs::path path = dir_ / "out.png";
  std::ofstream(path) << "old contents";
  Canvas canvas(4, 4);
  canvas.FillRect({0, 0, 4, 4}, kRed);
  ASSERT_TRUE(SaveFigure(canvas, path.string()).ok());

  const StatusOr<Image> png = DecodePng(ReadFile(path));
  ASSERT_TRUE(png.ok()) << png.status().message();
  EXPECT_EQ(png->At(3, 3), kRed);
  EXPECT_EQ(Listing(), std::set<std::string>{"out.png"});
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
  EXPECT_THAT(s.message(), HasSubstr(".pdf"));
  EXPECT_THAT(SaveFigure(canvas, (dir_ / "plot").string()).message(), HasSubstr("no extension"));
  EXPECT_TRUE(Listing().empty());
}

TEST_F(PlotFileTest, SaveFigureIntoAMissingDirectoryIsAnError) {
  for (const char* name : {"plot.svg", "plot.png", "plot.pdf"}) {
    const std::string path = (dir_ / "missing" / name).string();
    const Status s = SaveFigure(Canvas(10, 10), path);
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.message(), HasSubstr(path));
    EXPECT_THAT(s.message(), HasSubstr("No such file or directory"));
  }
}

}  // namespace
}  // namespace dfc::plot
