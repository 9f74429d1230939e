// The maze figure by the colours of its rendered pixels: every wall cell's centre is wall-coloured
// and every free cell's is not (walls span the cell centre +- 2, row 0 at the bottom, one unit as
// long in x as in y), the goal, risky cells and teleporters are tinted, and trajectories pass
// through the pixels of their points in their palette colour, break at jumps (teleports) and
// fade when there are many.
#include "actor/maze_figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/plot/render.h"

namespace dfc::actor {
namespace {

using plot::Rgb;

MazeSpec Spec(const std::string& name) {
  auto spec = FindMazeSpec(name);
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  return *spec;
}

// The rendered figure, read back at world coordinates.
struct Rendered {
  explicit Rendered(const plot::Figure& figure)
      : t(figure.Transform()), image(plot::RasterizeCanvas(figure.Render())) {}
  Rgb At(double x, double y) const {
    return image.At(static_cast<int>(std::floor(t.PixelX(x))),
                    static_cast<int>(std::floor(t.PixelY(y))));
  }
  Rgb AtCell(Cell c) const { return At(tasks::CellCenter(c)[0], tasks::CellCenter(c)[1]); }

  plot::DataTransform t;
  plot::Image image;
};

bool SameCell(Cell a, Cell b) { return a.i == b.i && a.j == b.j; }

TEST(MazeFigureTest, WallCellsAreFilledAndFreeCellsAreNot) {
  const MazeSpec spec = Spec("pointmaze-medium-navigate-v0");
  const Rendered r(MakeMazeFigure(spec));
  const MazeGrid grid(*spec.map);
  int walls = 0, free = 0;
  for (int i = 0; i < grid.rows(); ++i) {
    for (int j = 0; j < grid.cols(); ++j) {
      const Cell c{i, j};
      const Rgb px = r.AtCell(c);
      if (!grid.Free(c)) {
        EXPECT_EQ(px, kMazeWallColor) << i << "," << j;
        ++walls;
        continue;
      }
      ++free;
      EXPECT_NE(px, kMazeWallColor) << i << "," << j;
      // Start and goal carry markers; every other free cell is bare floor.
      if (!SameCell(c, spec.start) && !SameCell(c, spec.goal)) {
        EXPECT_EQ(px, plot::kWhite) << i << "," << j;
      }
    }
  }
  EXPECT_EQ(walls + free, 64);
  EXPECT_GT(walls, 0);
  EXPECT_GT(free, 0);
}

TEST(MazeFigureTest, WallsSpanTheirCellAndRowZeroIsAtTheBottom) {
  const MazeSpec spec = Spec("pointmaze-medium-navigate-v0");
  const Rendered r(MakeMazeFigure(spec));
  // Row 3 is "##...###": wall (3,1) has free (3,2) on its right; their shared edge is at x = 2.
  const auto wall = tasks::CellCenter({3, 1});
  EXPECT_EQ(r.At(wall[0] + 1.7, wall[1]), kMazeWallColor);
  EXPECT_EQ(r.At(wall[0] + 2.3, wall[1]), plot::kWhite);
  // y grows with the row index and points up on the page.
  EXPECT_GT(r.t.PixelY(tasks::CellCenter({1, 1})[1]), r.t.PixelY(tasks::CellCenter({6, 1})[1]));
  // Equal aspect: a cell is as many pixels wide as tall.
  EXPECT_DOUBLE_EQ(r.t.PixelX(4) - r.t.PixelX(0), r.t.PixelY(0) - r.t.PixelY(4));
}

TEST(MazeFigureTest, TheLegendStripLiesRightOfTheMaze) {
  const MazeSpec spec = Spec("pointmaze-medium-navigate-v0");
  const double maze_right = 4.0 * 8 - 6;  // right edge of column 7
  EXPECT_GT(MakeMazeFigure(spec).Transform().x_hi(), maze_right + 4);
  EXPECT_DOUBLE_EQ(MakeMazeFigure(spec, {.legend = false}).Transform().x_hi(), maze_right);
}

TEST(MazeFigureTest, GoalRiskyCellsAndTeleportersAreTinted) {
  {
    const MazeSpec spec = Spec("pointmaze-medium-navigate-v0");
    const Rendered r(MakeMazeFigure(spec));
    const Rgb goal = r.AtCell(spec.goal);  // gold at 0.6 over white
    EXPECT_GT(goal.r, 240);
    EXPECT_LT(goal.b, 150);
    // Outside the success radius (1) but inside the goal's cell: floor.
    const auto g = tasks::CellCenter(spec.goal);
    EXPECT_EQ(r.At(g[0] + 1.5, g[1]), plot::kWhite);
  }
  {
    const MazeSpec spec = Spec("pointmaze-risky-v0");
    const Rendered r(MakeMazeFigure(spec));
    for (const Cell c : spec.risky->cells) {
      const Rgb px = r.AtCell(c);  // orange at 0.3 over white
      EXPECT_NE(px, plot::kWhite);
      EXPECT_GT(px.r, px.g);
      EXPECT_GT(px.g, px.b);
    }
    EXPECT_EQ(r.AtCell({4, 4}), plot::kWhite);  // the safe detour is not tinted
  }
  {
    const MazeSpec spec = Spec("pointmaze-teleport-navigate-v0");
    const Rendered r(MakeMazeFigure(spec));
    for (const Cell c : spec.teleporters->inbound) {
      const Rgb px = r.AtCell(c);  // purple at 0.35 over white
      EXPECT_NE(px, plot::kWhite);
      EXPECT_GT(px.b, px.g);
    }
    for (const Cell c : spec.teleporters->outbound) EXPECT_EQ(r.AtCell(c), kMazeTeleportColor);
  }
}

TEST(MazeFigureTest, TrajectoriesPassThroughTheirPixelsInPaletteColours) {
  const MazeSpec spec = Spec("pointmaze-medium-navigate-v0");
  plot::Figure figure = MakeMazeFigure(spec);
  // Along row 1 from cell (1,1) to (1,2), and up column 6 from (5,6) towards (6,6).
  const std::vector<XyPath> paths = {{{0.0, 2.0, 4.0}, {0.0, 0.0, 0.0}},
                                     {{20.0, 20.0}, {16.0, 18.5}}};
  AddTrajectories(figure, paths, {.width = 4.0});
  const Rendered r(figure);
  EXPECT_EQ(r.At(1.0, 0.0), plot::PaletteColor(0));
  EXPECT_EQ(r.At(3.0, 0.0), plot::PaletteColor(0));
  EXPECT_EQ(r.At(4.0, 0.0), plot::PaletteColor(0));  // the end dot
  EXPECT_EQ(r.At(20.0, 17.0), plot::PaletteColor(1));
  EXPECT_EQ(r.At(2.0, 1.0), plot::kWhite);  // 1 unit (20 px) beside the first line
  EXPECT_EQ(r.At(5.0, 0.0), plot::kWhite);  // past its end
}

TEST(MazeFigureTest, AJumpBreaksTheLine) {
  plot::Figure figure = MakeMazeFigure(Spec("pointmaze-medium-navigate-v0"));
  // Up column 1: a step, a teleport-like jump of 11 units, a step.
  AddTrajectories(figure, {{{0.0, 0.0, 0.0, 0.0}, {0.0, 1.0, 12.0, 13.0}}}, {.width = 4.0});
  const Rendered r(figure);
  EXPECT_EQ(r.At(0.0, 0.5), plot::PaletteColor(0));
  EXPECT_EQ(r.At(0.0, 12.5), plot::PaletteColor(0));
  // Cell (2,1), on the jump: at most a thin translucent dash, never the walked line's colour.
  EXPECT_NE(r.At(0.0, 4.0), plot::PaletteColor(0));
  EXPECT_NE(r.At(0.0, 5.0), plot::PaletteColor(0));
}

TEST(MazeFigureTest, ManyTrajectoriesFade) {
  EXPECT_FLOAT_EQ(TrajectoryAlpha({}, 1), 1.0f);
  EXPECT_FLOAT_EQ(TrajectoryAlpha({}, kOpaqueTrajectories), 1.0f);
  EXPECT_FLOAT_EQ(TrajectoryAlpha({}, 4 * kOpaqueTrajectories), 0.25f);
  EXPECT_FLOAT_EQ(TrajectoryAlpha({}, 1000), 0.15f);
  EXPECT_FLOAT_EQ(TrajectoryAlpha({.alpha = 0.3f}, 1), 0.3f);

  // Forty paths, only the first with finite points: it is drawn at alpha 0.25 over white.
  plot::Figure figure = MakeMazeFigure(Spec("pointmaze-medium-navigate-v0"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<XyPath> paths(40, XyPath{{nan, nan}, {nan, nan}});
  paths[0] = {{0.0, 4.0}, {0.0, 0.0}};
  AddTrajectories(figure, paths, {.width = 4.0});
  const Rgb px = Rendered(figure).At(2.0, 0.0);
  const Rgb blue = plot::PaletteColor(0);
  EXPECT_NEAR(px.r, 0.25 * blue.r + 0.75 * 255, 2);
  EXPECT_NEAR(px.g, 0.25 * blue.g + 0.75 * 255, 2);
  EXPECT_NEAR(px.b, 0.25 * blue.b + 0.75 * 255, 2);
}

}  // namespace
}  // namespace dfc::actor
