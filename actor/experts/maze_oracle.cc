#include "actor/experts/maze_oracle.h"

#include <cmath>

namespace dfc::actor {

void MazeOracle::SetGoal(Cell goal, const std::vector<Cell>& blocked) {
  goal_ = goal;
  distances_ = grid_->Distances(goal, blocked);
  fallback_ = blocked.empty() ? std::vector<int>{} : grid_->Distances(goal);
}

std::array<double, 2> MazeOracle::Subgoal(std::array<double, 2> xy) const {
  const Cell here = grid_->CellAt(xy[0], xy[1]);
  if (here.i == goal_.i && here.j == goal_.j) return grid_->Center(goal_);
  const std::vector<int>& dist =
      distances_[grid_->Index(here)] == MazeGrid::kUnreachable && !fallback_.empty() ? fallback_
                                                                                     : distances_;
  int best = MazeGrid::kUnreachable;
  Cell next = goal_;  // cut off from the goal (should not happen): head straight for it
  for (const Cell n : MazeGrid::Neighbours(here)) {
    if (!grid_->Free(n)) continue;
    const int d = dist[grid_->Index(n)];
    if (d < best) {
      best = d;
      next = n;
    }
  }
  return grid_->Center(next);
}

std::array<double, 2> MazeOracle::Direction(std::array<double, 2> xy) const {
  const auto target = Subgoal(xy);
  const double dx = target[0] - xy[0], dy = target[1] - xy[1];
  const double norm = std::hypot(dx, dy);
  if (norm < 1e-12) return {0.0, 0.0};
  return {dx / norm, dy / norm};
}

}  // namespace dfc::actor
