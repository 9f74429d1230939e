// Tests deploy/cli/return_figure.cc and curve_figures.cc (part of the binary): the return
// distributions of `dfc report` / `dfc inspect --plot` as CDF steps at the right pixels, with a
// legend entry per distribution, and the metrics page of `dfc plot curves` / `dfc report`
// without panels for flags.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <variant>
#include <vector>

#include "common/log/csv_table.h"
#include "common/plot/color.h"
#include "common/plot/render.h"
#include "deploy/cli/curve_figures.h"
#include "deploy/cli/return_figure.h"

namespace dfc::deploy {
namespace {

using ::testing::Contains;
using ::testing::Not;

std::vector<std::string> Texts(const plot::Canvas& canvas) {
  std::vector<std::string> texts;
  for (const plot::DrawItem& item : canvas.items()) {
    if (const auto* t = std::get_if<plot::TextShape>(&item.shape)) texts.push_back(t->text);
  }
  return texts;
}

TEST(ReturnFigureTest, MainCriticQuantilesAreACdfStepAtTheirValues) {
  // Four quantiles 1..4 and no other series: F is 0.5 on [2, 3) and steps from 0.25 to 0.5 at 2.
  const plot::Figure f = ReturnCdfFigure({.title = "t", .main = {1, 2, 3, 4}});
  const plot::DataTransform t = f.Transform();
  EXPECT_LT(t.x_lo(), 1.0);
  EXPECT_GT(t.x_hi(), 4.0);
  const plot::Image img = plot::RasterizeCanvas(f.Render());
  auto at = [&](double x, double y) {
    const plot::Point p = t.ToPixel(x, y);
    return img.At(static_cast<int>(p.x), static_cast<int>(p.y));
  };
  const plot::Rgb blue = plot::PaletteColor(0);
  EXPECT_EQ(at(2.5, 0.5), blue);              // the flat part between the 2nd and 3rd quantile
  EXPECT_EQ(at(2.0, 0.375), blue);            // the riser at the 2nd quantile
  EXPECT_NE(at(2.5, 0.375), blue);            // below the flat part, off the riser: nothing drawn
  EXPECT_EQ(at(t.x_lo() + 0.01, 0.0), blue);  // 0 from the left edge
  EXPECT_EQ(at(t.x_hi() - 0.01, 1.0), blue);  // 1 to the right edge
  EXPECT_THAT(Texts(f.Render()), Contains("main critic (4 quantiles)"));
  EXPECT_THAT(Texts(f.Render()), Contains("P(return <= x)"));
}

TEST(ReturnFigureTest, TruthHuberFlowAndMeanAppearOnlyWhenGiven) {
  const plot::Figure all = ReturnCdfFigure({.title = "t",
                                            .main = {0, 1},
                                            .flow = {0.5, 1.5, 2},
                                            .truth = {-1, 0, 1, 2, 3},
                                            .truth_label = "truth (5 rollouts)",
                                            .huber = {0.2, 0.8},
                                            .huber_label = "Huber quantiles",
                                            .mean = 0.5});
  const std::vector<std::string> texts = Texts(all.Render());
  for (const char* label : {"main critic (2 quantiles)", "flow critic (3 ODE samples)",
                            "truth (5 rollouts)", "Huber quantiles", "mean 0.50"}) {
    EXPECT_THAT(texts, Contains(label));
  }
  EXPECT_LT(all.Transform().x_lo(), -1.0);  // the truth's range is on the axis
  EXPECT_GT(all.Transform().x_hi(), 3.0);

  const std::vector<std::string> critics_only =
      Texts(ReturnCdfFigure({.title = "t", .main = {0, 1}}).Render());
  EXPECT_THAT(critics_only, Not(Contains("truth (5 rollouts)")));
  EXPECT_THAT(critics_only, Not(Contains("flow critic (0 ODE samples)")));
}

TEST(EvalCurveFigureTest, LabelsTheOnlineMarkerAndTheBand) {
  logging::CsvTable log{.path = "eval.csv",
                        .columns = {"step", "success", "success_std"},
                        .values = {{0, 100, 200}, {0, 50, 90}, {0, 10, 5}}};
  const StatusOr<plot::Figure> f =
      EvalCurveFigure(log, "success", "success_std", {"success", "success rate (%)", 150, 0, 100});
  ASSERT_TRUE(f.ok()) << f.status().message();
  const std::vector<std::string> texts = Texts(f->Render());
  for (const char* text :
       {"success", "success rate (%)", "step", "online", "success \u00b1 success_std"}) {
    EXPECT_THAT(texts, Contains(text));
  }
}

TEST(EvalCurveFigureTest, TheStdBandIsFilledBetweenItsEdgesAndNowhereElse) {
  // success 50 +- 20 at steps 0 and 100: the band spans 30..70 throughout.
  logging::CsvTable log{.path = "eval.csv",
                        .columns = {"step", "success", "success_std"},
                        .values = {{0, 100}, {50, 50}, {20, 20}}};
  const StatusOr<plot::Figure> f = EvalCurveFigure(log, "success", "success_std", {"s", "%"});
  ASSERT_TRUE(f.ok()) << f.status().message();
  const plot::DataTransform t = f->Transform();
  const plot::Image img = plot::RasterizeCanvas(f->Render());
  auto at = [&](double x, double y) {
    const plot::Point p = t.ToPixel(x, y);
    return img.At(static_cast<int>(p.x), static_cast<int>(p.y));
  };
  const plot::Rgb in = at(25, 63), in_low = at(75, 37);  // off the grid lines
  EXPECT_EQ(in, in_low);                                 // one even fill
  EXPECT_NE(in, plot::kWhite);
  EXPECT_NE(in, plot::PaletteColor(0));  // translucent, lighter than the line
  EXPECT_GT(in.b, in.r);                 // a tint of the line's blue
  EXPECT_EQ(at(25, 71), plot::kWhite);   // above the band
  EXPECT_EQ(at(75, 29), plot::kWhite);   // below it
}

TEST(MetricsPageTest, FlagColumnsGetNoPanel) {
  logging::CsvTable log{
      .path = "metrics.csv",
      .columns = {"step", "wall_s", "critic_loss", "online", "actor_loss"},
      .values = {{0, 100, 200}, {0.1, 0.2, 0.3}, {2.0, 1.0, 0.5}, {0, 0, 1}, {-1, 0, 1}}};
  const StatusOr<MetricsPage> page = MakeMetricsPage(log, std::nullopt);
  ASSERT_TRUE(page.ok()) << page.status().message();
  EXPECT_EQ(page->plotted, 3 - 1);  // critic_loss and actor_loss; actor_loss has a -1, no flag
  const std::vector<std::string> texts = Texts(page->canvas);
  EXPECT_THAT(texts, Contains("critic_loss"));
  EXPECT_THAT(texts, Contains("actor_loss"));
  EXPECT_THAT(texts, Not(Contains("online")));

  logging::CsvTable flags_only{
      .path = "metrics.csv", .columns = {"step", "online"}, .values = {{0, 1}, {0, 1}}};
  const StatusOr<MetricsPage> none = MakeMetricsPage(flags_only, std::nullopt);
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.status().message(), ::testing::HasSubstr("flags"));
}

}  // namespace
}  // namespace dfc::deploy
