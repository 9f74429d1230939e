// The maze layouts and evaluation tasks of OGBench's locomaze (pointmaze / antmaze), as published
// (docs/tasks.md, "Maze maps and evaluation tasks"), and D4RL's antmaze umaze: '#' wall, '.' free.
// Cell (i, j) has its centre at x = 4 j - 4, y = 4 i - 4 (maze unit 4, offset 4); medium and large
// are D4RL's layouts too. Two layouts of our own sit beside them (actor/envs/maze_specs.cc
// documents their tasks): "tworoute" (two equally short routes around a central block: multimodal
// expert actions) and "risky" (a short corridor with random penalties beside a long safe detour:
// multimodal returns). Pure data, shared by the dataset relabelling (replay/) and the environments
// (actor/).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace dfc::tasks {

struct Cell {
  int i = 0;
  int j = 0;
};

struct MazeTask {
  Cell init;
  Cell goal;
};

struct MazeMap {
  std::string name;  // "medium", "large", "giant", "teleport", "umaze", "tworoute", "risky"
  std::vector<std::string> rows;  // '#' wall, '.' free
  std::vector<MazeTask> tasks;    // task1 .. task5 (OGBench), a single task for our own mazes
};

inline constexpr double kMazeUnit = 4.0;

// Centre of a cell in world coordinates.
inline std::array<double, 2> CellCenter(Cell c) {
  return {kMazeUnit * c.j - kMazeUnit, kMazeUnit * c.i - kMazeUnit};
}

// The map called `name`, or nullptr.
const MazeMap* FindMazeMap(const std::string& name);

}  // namespace dfc::tasks
