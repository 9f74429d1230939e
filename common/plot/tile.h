// TileCanvases: several rendered canvases (small figures) laid out as one image in a grid, row by
// row, for a page of learning curves (`dfc plot curves`). Every primitive of every tile is copied
// into the result, moved by the tile's offset, with its clip rectangle moved along, so the page
// renders the same in SVG and PNG as the tiles do alone.
//
// Thread-safety: a pure function of its arguments.
#pragma once

#include <vector>

#include "common/plot/canvas.h"

namespace dfc::plot {

// Cells are as wide as the widest tile and as tall as the tallest; a tile smaller than its cell
// sits at the cell's top-left, on white. `tiles` is non-empty, columns >= 1, and the page fits
// Canvas::kMaxSide (DFC_CHECKs; MaxTilesPerPage says how many tiles of a size fit).
Canvas TileCanvases(const std::vector<Canvas>& tiles, int columns);

// The number of tiles of tile_width x tile_height that fit a page `columns` wide.
int MaxTilesPerPage(int tile_width, int tile_height, int columns);

}  // namespace dfc::plot
