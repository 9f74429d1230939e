// TileCanvases: tiles land in a row-major grid of equal cells, each primitive moved by its tile's
// offset with its clip rectangle, so the page's pixels are the tiles' pixels side by side.
#include "common/plot/tile.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/plot/render.h"

namespace dfc::plot {
namespace {

constexpr Rgb kRed{220, 20, 30};
constexpr Rgb kBlue{20, 40, 200};

// A w x h canvas with a filled square of `color` at (10, 10)-(30, 30).
Canvas Square(int w, int h, Rgb color) {
  Canvas c(w, h);
  c.FillRect({10, 10, 20, 20}, color);
  return c;
}

TEST(TileTest, TilesFillARowMajorGridOfEqualCells) {
  const Canvas page = TileCanvases(
      {Square(100, 60, kRed), Square(100, 60, kBlue), Square(80, 50, kRed), Square(100, 60, kBlue)},
      /*columns=*/2);
  EXPECT_EQ(page.width(), 200);
  EXPECT_EQ(page.height(), 120);
  const Image img = RasterizeCanvas(page);
  EXPECT_EQ(img.At(20, 20), kRed);    // tile 0 at (0, 0)
  EXPECT_EQ(img.At(120, 20), kBlue);  // tile 1 at (100, 0)
  EXPECT_EQ(img.At(20, 80), kRed);    // tile 2 at (0, 60)
  EXPECT_EQ(img.At(120, 80), kBlue);  // tile 3 at (100, 60)
  EXPECT_EQ(img.At(50, 20), kWhite);  // outside the squares
  EXPECT_EQ(page.items().size(), 4u);
}

TEST(TileTest, ClipRectanglesMoveWithTheirTile) {
  Canvas clipped(100, 60);
  clipped.SetClip({0, 0, 20, 60});
  clipped.FillRect({0, 0, 100, 60}, kRed);  // only x < 20 shows
  const Image img = RasterizeCanvas(TileCanvases({Square(100, 60, kBlue), clipped}, 2));
  EXPECT_EQ(img.At(110, 30), kRed);
  EXPECT_EQ(img.At(130, 30), kWhite);
  EXPECT_EQ(img.At(20, 20), kBlue);  // the first tile is untouched by the second's clip
}

TEST(TileTest, PolygonsMoveWithTheirTile) {
  Canvas triangle(100, 60);
  triangle.FillPolygon({{0, 0}, {40, 0}, {0, 40}}, kRed);
  const Image img = RasterizeCanvas(TileCanvases({Square(100, 60, kBlue), triangle}, 2));
  EXPECT_EQ(img.At(105, 5), kRed);
  EXPECT_EQ(img.At(5, 45), kWhite);  // the first tile has no triangle
  EXPECT_EQ(img.At(135, 35), kWhite);
}

TEST(TileTest, FewerTilesThanColumnsMakeOneRowOfThatManyCells) {
  const Canvas page = TileCanvases({Square(100, 60, kRed)}, /*columns=*/3);
  EXPECT_EQ(page.width(), 100);
  EXPECT_EQ(page.height(), 60);
  EXPECT_EQ(MaxTilesPerPage(400, 300, 3), 3 * (Canvas::kMaxSide / 300));
  EXPECT_EQ(MaxTilesPerPage(Canvas::kMaxSide, 10, 2), 0);
}

}  // namespace
}  // namespace dfc::plot
