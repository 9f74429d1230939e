// D4rlWaypoints: the waypoint controller of D4RL's antmaze data (its maze env's navigation
// policy; docs/tasks.md, "D4RL's antmaze data: play and diverse"), exactly as D4RL computes it,
// quirks included. Per step:
//
//   1. The ant's cell is D4RL's (i, j) = (int(1 + y'/4), int(1 + x'/4)) with x' = max(x, 1e-4),
//      y' = max(y, 1e-4). D4RL and dfc place cell (i, j)'s centre at the same xy,
//      (4 j - 4, 4 i - 4) (D4RL: j * 4 - torso_x with the S cell (1, 1) at the origin; dfc:
//      tasks::CellCenter), so 1 + x/4 = j + (x - centre_j)/4 and the truncation gives j for
//      x in [centre_j, centre_j + 4): D4RL's cell j is the square from cell j's centre to cell
//      j+1's, half a cell off the walls. In the left / lower half of a cell the ant counts as
//      being in the cell before, and it turns toward the next cell half a cell early (it cuts
//      corners). The cell can be a wall; D4RL's search still starts from it.
//   2. The target cell is the goal's xy mapped the same way; D4RL's goals (the G cell's centre
//      plus 0 .. 1.5) map to their G cell.
//   3. The next cell is D4RL's breadth-first search from the target, expanding each cell's
//      neighbours in the order (i, j-1), (i, j+1), (i+1, j), (i-1, j): the first expanded cell
//      that has the ant's cell as a neighbour. (D4RL marks cells visited when it expands them,
//      so its lists hold duplicates; a duplicate is expanded after its first copy, which did not
//      find the ant's cell, so it never changes the answer.) That is: of the ant's cell's
//      neighbours reached by one BFS from the target, the one expanded first, which this class
//      tabulates once per goal. The ant's cell being the target gives the target.
//   4. The waypoint is the goal's xy when the next cell is the target (from the target's cell
//      and from every cell beside it), and otherwise the next cell's centre plus U(0, 1) per
//      coordinate, drawn anew at every step.
// Where no free cell is reachable from the ant's cell (D4RL raises an error) the waypoint is the
// goal.
//
// Owns the next-cell table of its goal. Thread-safety: none; one per env.
#pragma once

#include <array>
#include <vector>

#include "actor/envs/maze_grid.h"
#include "common/rng.h"

namespace dfc::actor {

class D4rlWaypoints {
 public:
  explicit D4rlWaypoints(const MazeGrid& grid) : grid_(&grid) {}

  // D4RL's cell of a point (step 1), clamped to the map.
  Cell CellOf(std::array<double, 2> xy) const;

  void SetGoal(std::array<double, 2> goal);
  Cell target() const { return target_; }
  // The next cell from `from` (any cell of the map, walls included) toward the target (step 3).
  Cell NextCell(Cell from) const { return next_[grid_->Index(from)]; }

  // The waypoint for the ant at `xy` (step 4); draws two U(0, 1) from `rng` unless it is the goal.
  std::array<double, 2> Waypoint(std::array<double, 2> xy, Rng& rng) const;

 private:
  const MazeGrid* grid_;
  std::array<double, 2> goal_{};
  Cell target_;
  std::vector<Cell> next_;  // by MazeGrid::Index
};

}  // namespace dfc::actor
