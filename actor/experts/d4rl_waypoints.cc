#include "actor/experts/d4rl_waypoints.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <deque>

namespace dfc::actor {
namespace {

bool Same(Cell a, Cell b) { return a.i == b.i && a.j == b.j; }

// D4RL's expansion order: left, right, down, up.
std::array<Cell, 4> D4rlNeighbours(Cell c) {
  return {{{c.i, c.j - 1}, {c.i, c.j + 1}, {c.i + 1, c.j}, {c.i - 1, c.j}}};
}

}  // namespace

Cell D4rlWaypoints::CellOf(std::array<double, 2> xy) const {
  const double x = std::max(xy[0], 1e-4), y = std::max(xy[1], 1e-4);
  const int i = static_cast<int>(1.0 + y / tasks::kMazeUnit);  // truncation, as Python's int()
  const int j = static_cast<int>(1.0 + x / tasks::kMazeUnit);
  return {std::clamp(i, 0, grid_->rows() - 1), std::clamp(j, 0, grid_->cols() - 1)};
}

void D4rlWaypoints::SetGoal(std::array<double, 2> goal) {
  goal_ = goal;
  target_ = CellOf(goal);
  const int cells = grid_->rows() * grid_->cols();
  // The expansion rank of every cell the BFS from the target reaches (INT_MAX: never).
  std::vector<int> rank(static_cast<std::size_t>(cells), INT_MAX);
  std::deque<Cell> queue{target_};
  std::vector<char> seen(static_cast<std::size_t>(cells), 0);
  seen[grid_->Index(target_)] = 1;
  for (int r = 0; !queue.empty(); ++r) {
    const Cell c = queue.front();
    queue.pop_front();
    rank[grid_->Index(c)] = r;
    for (const Cell n : D4rlNeighbours(c)) {
      if (!grid_->Free(n) || seen[grid_->Index(n)]) continue;
      seen[grid_->Index(n)] = 1;
      queue.push_back(n);
    }
  }
  next_.assign(static_cast<std::size_t>(cells), target_);
  for (int i = 0; i < grid_->rows(); ++i) {
    for (int j = 0; j < grid_->cols(); ++j) {
      const Cell from{i, j};
      if (Same(from, target_)) continue;
      int best = INT_MAX;
      for (const Cell n : D4rlNeighbours(from)) {
        if (n.i < 0 || n.j < 0 || n.i >= grid_->rows() || n.j >= grid_->cols()) continue;
        const int r = rank[grid_->Index(n)];
        if (r < best) {
          best = r;
          next_[grid_->Index(from)] = n;
        }
      }
    }
  }
}

std::array<double, 2> D4rlWaypoints::Waypoint(std::array<double, 2> xy, Rng& rng) const {
  const Cell next = NextCell(CellOf(xy));
  if (Same(next, target_)) return goal_;
  const auto centre = tasks::CellCenter(next);
  const double dx = rng.Uniform(0, 1);
  const double dy = rng.Uniform(0, 1);
  return {centre[0] + dx, centre[1] + dy};
}

}  // namespace dfc::actor
