#include "actor/envs/maze_mjcf.h"

#include <sstream>

namespace dfc::actor {

std::string PointMazeMjcf(const tasks::MazeMap& map) {
  const double half = tasks::kMazeUnit / 2;
  std::ostringstream x;
  x << "<mujoco model=\"pointmaze-" << map.name << "\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    // Euler integration: in free space one substep moves the point by exactly dt * qvel.
    << "  <option timestep=\"" << kPointTimestep << "\" gravity=\"0 0 0\" integrator=\"Euler\"/>\n"
    << "  <default><geom condim=\"1\" friction=\"0 0 0\"/></default>\n"
    << "  <worldbody>\n"
    // Floor and walls are static; conaffinity 0 on walls so they never collide with each other.
    << "    <geom name=\"floor\" type=\"plane\" size=\"100 100 0.1\" pos=\"0 0 -0.5\" "
       "contype=\"0\" conaffinity=\"0\" rgba=\"0.9 0.9 0.9 1\"/>\n";
  for (std::size_t i = 0; i < map.rows.size(); ++i) {
    for (std::size_t j = 0; j < map.rows[i].size(); ++j) {
      if (map.rows[i][j] != '#') continue;
      const auto c = tasks::CellCenter({static_cast<int>(i), static_cast<int>(j)});
      x << "    <geom name=\"wall_" << i << "_" << j << "\" type=\"box\" pos=\"" << c[0] << " "
        << c[1] << " 0\" size=\"" << half << " " << half << " 1\" contype=\"1\" "
        << "conaffinity=\"0\" rgba=\"0.4 0.4 0.5 1\"/>\n";
    }
  }
  x << "    <body name=\"point\" pos=\"0 0 0\">\n"
    << "      <joint name=\"x\" type=\"slide\" axis=\"1 0 0\" damping=\"0\"/>\n"
    << "      <joint name=\"y\" type=\"slide\" axis=\"0 1 0\" damping=\"0\"/>\n"
    << "      <geom name=\"point\" type=\"sphere\" size=\"" << kPointRadius
    << "\" contype=\"0\" conaffinity=\"1\" mass=\"1\" rgba=\"0.8 0.3 0.2 1\"/>\n"
    << "    </body>\n"
    << "  </worldbody>\n"
    << "</mujoco>\n";
  return x.str();
}

}  // namespace dfc::actor
