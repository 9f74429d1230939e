// The maze layouts and evaluation tasks of OGBench's locomaze (pointmaze / antmaze), as published
// (notes/envs.md section 2.4): '#' wall, '.' free. Cell (i, j) has its centre at
// x = 4 j - 4, y = 4 i - 4 (maze unit 4, offset 4); medium and large are D4RL's layouts too.
// Pure data, shared by the dataset relabelling (replay/) and the environments (actor/).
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
  std::string name;               // "medium", "large", "giant", "teleport"
  std::vector<std::string> rows;  // '#' wall, '.' free
  std::array<MazeTask, 5> tasks;  // task1 .. task5
};

inline constexpr double kMazeUnit = 4.0;

// Centre of a cell in world coordinates.
inline std::array<double, 2> CellCenter(Cell c) {
  return {kMazeUnit * c.j - kMazeUnit, kMazeUnit * c.i - kMazeUnit};
}

// The map called `name`, or nullptr.
const MazeMap* FindMazeMap(const std::string& name);

}  // namespace dfc::tasks
