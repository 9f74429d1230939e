#include "actor/envs/manip_mjcf.h"

#include <sstream>

#include "actor/envs/manip_robot_mjcf.h"

namespace dfc::actor {
namespace {

struct Wall {
  const char* pos;
  const char* half;
};
// Invisible walls around the cube workspace: x in [0.22, 0.63], y in [-0.38, 0.38].
constexpr Wall kWalls[4] = {{"0.22 0 0.1", "0.003 0.38 0.2"},
                            {"0.425 -0.38 0.1", "0.205 0.003 0.2"},
                            {"0.63 0 0.1", "0.003 0.38 0.2"},
                            {"0.425 0.38 0.1", "0.205 0.003 0.2"}};

}  // namespace

std::string ManipMjcf(const tasks::ManipLayout& layout, const std::string& objects_xml) {
  const RobotMjcf robot = ManipRobotMjcf();
  std::ostringstream x;
  x << "<mujoco model=\"manip-" << layout.scene << "\">\n"
    << ManipOptionsMjcf() << "  <default>\n"
    << robot.defaults << "  </default>\n"
    << "  <worldbody>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"1 1 0.01\" contype=\"1\" "
       "conaffinity=\"1\"/>\n";
  for (int i = 0; i < 4; ++i) {
    x << "    <geom name=\"wall_" << i << "\" type=\"box\" pos=\"" << kWalls[i].pos << "\" size=\""
      << kWalls[i].half << "\" contype=\"0\" conaffinity=\"2\" group=\"4\"/>\n";
  }
  x << robot.body;
  // Cubes: where they spawn is overwritten by every reset.
  for (int i = 0; i < layout.cubes; ++i) {
    x << "    <body name=\"object_" << i << "\" pos=\"0.425 "
      << -0.05 * (layout.cubes - 1) + 0.1 * i << " 0.02\">\n"
      << "      <freejoint name=\"object_joint_" << i << "\"/>\n"
      << "      <geom name=\"object_geom_" << i << "\" type=\"box\" size=\"" << kCubeHalf << " "
      << kCubeHalf << " " << kCubeHalf << "\" density=\"" << kCubeDensity
      << "\" solref=\"0.004 1\" friction=\"1 0.005 0.0001\" condim=\"3\" contype=\"3\" "
         "conaffinity=\"1\"/>\n"
      << "    </body>\n";
  }
  x << objects_xml;
  for (int i = 0; i < layout.cubes; ++i) {
    x << "    <body name=\"object_target_" << i << "\" mocap=\"true\" pos=\"0 0 -0.3\">\n"
      << "      <geom type=\"box\" size=\"" << kCubeHalf << " " << kCubeHalf << " " << kCubeHalf
      << "\" contype=\"0\" conaffinity=\"0\" group=\"4\"/>\n"
      << "    </body>\n";
  }
  x << "  </worldbody>\n"
    << "  <tendon>\n"
    << robot.tendon << "  </tendon>\n"
    << "  <equality>\n"
    << robot.equality << "  </equality>\n"
    << "  <contact>\n"
    << robot.contact << "  </contact>\n"
    << "  <actuator>\n"
    << robot.actuator << "  </actuator>\n"
    << "</mujoco>\n";
  return x.str();
}

}  // namespace dfc::actor
