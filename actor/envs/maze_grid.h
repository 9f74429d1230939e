// MazeGrid: the geometry of a maze map (common/tasks/maze_maps.h) that envs, experts and plots
// need: which cells are free, the cell under a point, cell centres (x = 4j - 4, y = 4i - 4),
// OGBench's "vertex" cells, and breadth-first distances over free cells.
//
// Immutable after construction; safe to share between threads.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "common/tasks/maze_maps.h"

namespace dfc::actor {

using tasks::Cell;

class MazeGrid {
 public:
  explicit MazeGrid(const tasks::MazeMap& map);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  const std::string& name() const { return name_; }
  bool Free(Cell c) const;
  std::array<double, 2> Center(Cell c) const { return tasks::CellCenter(c); }
  // The cell whose square contains (x, y) (nearest centre), clamped to the map.
  Cell CellAt(double x, double y) const;
  std::vector<Cell> FreeCells() const;
  // Free cells that are not straight one-wide corridor pieces (free neighbours exactly left and
  // right, or exactly up and down): OGBench's random goals for navigate data.
  std::vector<Cell> VertexCells() const;

  // The four neighbours in OGBench's oracle order: (i-1, j), (i, j-1), (i+1, j), (i, j+1).
  static std::array<Cell, 4> Neighbours(Cell c);

  // BFS distance (in cells) from every cell to `goal` over free cells not in `blocked`;
  // kUnreachable for walls, blocked cells and cells cut off. Indexed by Index(cell).
  static constexpr int kUnreachable = 1 << 29;
  std::vector<int> Distances(Cell goal, const std::vector<Cell>& blocked = {}) const;
  int Index(Cell c) const { return c.i * cols_ + c.j; }

 private:
  std::string name_;
  int rows_ = 0;
  int cols_ = 0;
  std::vector<char> free_;
};

}  // namespace dfc::actor
