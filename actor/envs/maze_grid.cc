#include "actor/envs/maze_grid.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace dfc::actor {

MazeGrid::MazeGrid(const tasks::MazeMap& map)
    : name_(map.name),
      rows_(static_cast<int>(map.rows.size())),
      cols_(static_cast<int>(map.rows.at(0).size())),
      free_(static_cast<std::size_t>(rows_ * cols_)) {
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < cols_; ++j) free_[i * cols_ + j] = map.rows[i].at(j) == '.';
  }
}

bool MazeGrid::Free(Cell c) const {
  return c.i >= 0 && c.j >= 0 && c.i < rows_ && c.j < cols_ && free_[Index(c)] != 0;
}

Cell MazeGrid::CellAt(double x, double y) const {
  const int i = static_cast<int>(std::lround((y + tasks::kMazeUnit) / tasks::kMazeUnit));
  const int j = static_cast<int>(std::lround((x + tasks::kMazeUnit) / tasks::kMazeUnit));
  return {std::clamp(i, 0, rows_ - 1), std::clamp(j, 0, cols_ - 1)};
}

std::vector<Cell> MazeGrid::FreeCells() const {
  std::vector<Cell> cells;
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < cols_; ++j) {
      if (Free({i, j})) cells.push_back({i, j});
    }
  }
  return cells;
}

std::vector<Cell> MazeGrid::VertexCells() const {
  std::vector<Cell> cells;
  for (const Cell c : FreeCells()) {
    const bool up = Free({c.i - 1, c.j}), down = Free({c.i + 1, c.j});
    const bool left = Free({c.i, c.j - 1}), right = Free({c.i, c.j + 1});
    const bool horizontal = left && right && !up && !down;
    const bool vertical = up && down && !left && !right;
    if (!horizontal && !vertical) cells.push_back(c);
  }
  return cells;
}

std::array<Cell, 4> MazeGrid::Neighbours(Cell c) {
  return {{{c.i - 1, c.j}, {c.i, c.j - 1}, {c.i + 1, c.j}, {c.i, c.j + 1}}};
}

std::vector<int> MazeGrid::Distances(Cell goal, const std::vector<Cell>& blocked) const {
  std::vector<int> dist(free_.size(), kUnreachable);
  std::vector<char> open(free_);
  for (const Cell b : blocked) {
    if (Free(b)) open[Index(b)] = 0;
  }
  if (!Free(goal) || !open[Index(goal)]) return dist;
  std::deque<Cell> queue{goal};
  dist[Index(goal)] = 0;
  while (!queue.empty()) {
    const Cell c = queue.front();
    queue.pop_front();
    for (const Cell n : Neighbours(c)) {
      if (!Free(n) || !open[Index(n)] || dist[Index(n)] != kUnreachable) continue;
      dist[Index(n)] = dist[Index(c)] + 1;
      queue.push_back(n);
    }
  }
  return dist;
}

}  // namespace dfc::actor
