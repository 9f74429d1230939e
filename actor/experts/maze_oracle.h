// MazeOracle: OGBench's waypoint expert for mazes (docs/tasks.md, "The expert and data
// collection"). The subgoal is the centre of the neighbouring cell with the smallest BFS distance
// to the goal (ties broken by the neighbour order (i-1, j), (i, j-1), (i+1, j), (i, j+1): the first
// strict minimum wins), or the goal itself once in the goal's cell; the action is the unit vector
// toward the subgoal. A route (maze_specs.h) makes the BFS ignore some cells, so an expert can
// commit to one of two equally short paths for a whole episode. Where the route's cells cut the
// point off from the goal (noise pushed it into a blocked cell, or the goal needs them), the plain
// BFS decides.
//
// Owns the distance field of its current goal. Thread-safety: none; one per env.
#pragma once

#include <array>
#include <vector>

#include "actor/envs/maze_grid.h"

namespace dfc::actor {

class MazeOracle {
 public:
  explicit MazeOracle(const MazeGrid& grid) : grid_(&grid) {}

  void SetGoal(Cell goal, const std::vector<Cell>& blocked = {});
  Cell goal() const { return goal_; }
  // BFS distance of a cell to the goal (MazeGrid::kUnreachable for walls and blocked cells).
  int Distance(Cell c) const { return distances_[grid_->Index(c)]; }

  // The subgoal point for a point at xy.
  std::array<double, 2> Subgoal(std::array<double, 2> xy) const;
  // The unit direction from xy toward the subgoal (zero at the subgoal itself).
  std::array<double, 2> Direction(std::array<double, 2> xy) const;

 private:
  const MazeGrid* grid_;
  Cell goal_;
  std::vector<int> distances_;
  std::vector<int> fallback_;  // without the route's blocked cells (empty when none)
};

}  // namespace dfc::actor
