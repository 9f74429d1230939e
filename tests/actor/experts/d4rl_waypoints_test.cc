// actor/experts/d4rl_waypoints.h: D4RL's cell of a point is int(1 + xy/4), half a cell off the
// centres; the next cell is what D4RL's own list-based BFS returns, for every map, goal and cell
// (walls included); the waypoint is the next cell's centre plus U(0, 1) drawn at every call, or
// the goal's xy from the goal's cell and the cells beside it.
#include "actor/experts/d4rl_waypoints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "actor/envs/maze_grid.h"
#include "common/tasks/maze_maps.h"

namespace dfc::actor {
namespace {

bool Same(Cell a, Cell b) { return a.i == b.i && a.j == b.j; }

// D4RL's search as its maze env writes it: lists per layer, a cell marked visited when it is
// expanded (so the lists hold duplicates), neighbours left, right, down, up, and the answer the
// first expanded cell beside `current`. No path: the target (D4rlWaypoints' fallback; D4RL
// raises).
Cell ReferenceNext(const MazeGrid& grid, Cell current, Cell target) {
  if (Same(current, target)) return target;
  std::vector<char> visited(static_cast<std::size_t>(grid.rows() * grid.cols()), 0);
  std::vector<Cell> to_visit{target};
  while (!to_visit.empty()) {
    std::vector<Cell> next_visit;
    for (const Cell rc : to_visit) {
      visited[grid.Index(rc)] = 1;
      const Cell around[4] = {
          {rc.i, rc.j - 1}, {rc.i, rc.j + 1}, {rc.i + 1, rc.j}, {rc.i - 1, rc.j}};
      for (const Cell n : around) {
        if (Same(n, current)) return rc;
        if (!grid.Free(n) || visited[grid.Index(n)]) continue;
        next_visit.push_back(n);
      }
    }
    to_visit = std::move(next_visit);
  }
  return target;
}

const MazeGrid& Grid(const char* name) {
  static const MazeGrid umaze(*tasks::FindMazeMap("umaze"));
  static const MazeGrid medium(*tasks::FindMazeMap("medium"));
  static const MazeGrid large(*tasks::FindMazeMap("large"));
  const std::string n = name;
  return n == "umaze" ? umaze : n == "medium" ? medium : large;
}

TEST(D4rlWaypointsTest, TheCellIsIntOnePlusXyOverFourHalfACellOffTheCentres) {
  const MazeGrid& grid = Grid("umaze");
  const D4rlWaypoints w(grid);
  // Cell (1, 2)'s centre is (4, 0); its square is x in [2, 6). D4RL's cell 2 is x in [4, 8).
  EXPECT_TRUE(Same(w.CellOf({3.5, 0.5}), {1, 1}));  // physically in (1, 2), D4RL says (1, 1)
  EXPECT_TRUE(Same(grid.CellAt(3.5, 0.5), {1, 2}));
  EXPECT_TRUE(Same(w.CellOf({4.0, 0.0}), {1, 2}));  // from the centre on
  EXPECT_TRUE(Same(w.CellOf({7.99, 3.99}), {1, 2}));
  EXPECT_TRUE(Same(grid.CellAt(7.99, 3.99), {2, 3}));
  EXPECT_TRUE(Same(w.CellOf({8.0, 4.0}), {2, 3}));
  EXPECT_TRUE(Same(w.CellOf({-1.5, -1.9}), {1, 1}));  // xy clamped at 1e-4 first
}

TEST(D4rlWaypointsTest, TheNextCellIsD4rlsSearchForEveryGoalAndCell) {
  for (const char* name : {"umaze", "medium", "large"}) {
    const MazeGrid& grid = Grid(name);
    D4rlWaypoints w(grid);
    int compared = 0;
    for (const Cell target : grid.FreeCells()) {
      const auto c = grid.Center(target);
      w.SetGoal({c[0] + 0.7, c[1] + 1.2});  // D4RL's goals lie 0 .. 1.5 past the centre
      ASSERT_TRUE(Same(w.target(), target));
      for (int i = 0; i < grid.rows(); ++i) {
        for (int j = 0; j < grid.cols(); ++j) {
          const Cell want = ReferenceNext(grid, {i, j}, target);
          const Cell got = w.NextCell({i, j});
          ASSERT_TRUE(Same(got, want)) << name << " target (" << target.i << "," << target.j
                                       << ") from (" << i << "," << j << "): got (" << got.i << ","
                                       << got.j << "), D4RL (" << want.i << "," << want.j << ")";
          ++compared;
        }
      }
    }
    EXPECT_GT(compared, 100) << name;
  }
}

TEST(D4rlWaypointsTest, TheWaypointIsTheNextCentrePlusFreshUniformOrTheGoal) {
  const MazeGrid& grid = Grid("umaze");
  D4rlWaypoints w(grid);
  const std::array<double, 2> goal = {0.7, 8.9};  // G (3, 1) = (0, 8) plus D4RL's jitter
  w.SetGoal(goal);
  ASSERT_TRUE(Same(w.target(), {3, 1}));
  Rng rng(11);
  // From D4RL's (3, 2), beside the target, and from the target itself: the goal's xy.
  for (const std::array<double, 2> xy : {std::array<double, 2>{4.5, 8.5}, {0.5, 8.5}}) {
    const auto wp = w.Waypoint(xy, rng);
    EXPECT_EQ(wp[0], goal[0]);
    EXPECT_EQ(wp[1], goal[1]);
  }
  // From D4RL's (2, 3) the next cell is (3, 3), centre (8, 8): a new U(0, 1) offset every call.
  constexpr int kN = 4000;
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  std::array<double, 2> last{};
  int repeats = 0;
  for (int k = 0; k < kN; ++k) {
    const auto wp = w.Waypoint({8.5, 4.5}, rng);
    if (wp == last) ++repeats;
    last = wp;
    for (int d = 0; d < 2; ++d) {
      const double off = wp[d] - 8.0;
      ASSERT_GE(off, 0.0);
      ASSERT_LT(off, 1.0);
      sum[d] += off;
      sq[d] += off * off;
    }
  }
  EXPECT_EQ(repeats, 0);
  for (int d = 0; d < 2; ++d) {
    const double mean = sum[d] / kN, var = sq[d] / kN - mean * mean;
    EXPECT_NEAR(mean, 0.5, 0.02) << d;       // sd of the mean 0.0046: 4 sd
    EXPECT_NEAR(var, 1.0 / 12, 0.006) << d;  // sd of the variance 0.0012: 5 sd
  }
  // Half a cell off: physically in (1, 3) at x = 7 (left of its centre 8), D4RL's cell is (1, 2)
  // and the ant is still sent to (1, 3); past the centre it is sent down to (2, 3) already.
  const auto before = w.Waypoint({7.0, 0.5}, rng);
  EXPECT_GE(before[0], 8.0);
  EXPECT_LT(before[1], 1.0);
  const auto past = w.Waypoint({8.2, 0.5}, rng);
  EXPECT_GE(past[1], 4.0);
  EXPECT_LT(past[1], 5.0);
}

}  // namespace
}  // namespace dfc::actor
