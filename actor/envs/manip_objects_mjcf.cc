#include "actor/envs/manip_objects_mjcf.h"

#include <cmath>
#include <sstream>

#include "common/check.h"

namespace dfc::actor {
namespace {

// The objects' collision geoms: stiff, slightly soft contacts (OGBench's *_col classes). Group 4
// as upstream, so a viewer shows them in the same layer.
constexpr const char* kCol =
    "contype=\"1\" conaffinity=\"1\" condim=\"3\" group=\"4\" solimp=\"0.99 0.99 0.01\" "
    "solref=\"0.01 1\"";

// A rotation by `angle` radians about one axis (OGBench writes these as single-axis Euler
// angles; a quaternion needs no compiler angle setting).
std::string AxisQuat(char axis, double angle) {
  std::ostringstream q;
  q.precision(12);
  const double c = std::cos(angle / 2), s = std::sin(angle / 2);
  q << c << " " << (axis == 'x' ? s : 0.0) << " " << (axis == 'y' ? s : 0.0) << " "
    << (axis == 'z' ? s : 0.0);
  return q.str();
}

// One push button at (x, y): a static housing of four boxes round a hole (turned by -1.57 about
// x, so its local -y is world +z), and the button on a slide joint whose spring (stiffness 0.5,
// springref 0.5, far above the 0 limit) holds it up with a near-constant force.
void Button(std::ostringstream& x, int i, double px, double py, double top_site_y) {
  x << "    <body name=\"buttonbox_" << i << "\" pos=\"" << px << " " << py << " 0.048\" quat=\""
    << AxisQuat('x', -1.57) << "\">\n"
    << "      <geom type=\"box\" pos=\"0 0.0048 0.0288\" size=\"0.048 0.0408 0.0192\" " << kCol
    << "/>\n"
    << "      <geom type=\"box\" pos=\"0 0.0048 -0.0288\" size=\"0.048 0.0408 0.0192\" " << kCol
    << "/>\n"
    << "      <geom type=\"box\" pos=\"-0.0292 0.0048 0\" size=\"0.0188 0.0408 0.0096\" " << kCol
    << "/>\n"
    << "      <geom type=\"box\" pos=\"0.0292 0.0048 0\" size=\"0.0188 0.0408 0.0096\" " << kCol
    << "/>\n"
    << "      <site name=\"btntop_" << i << "\" pos=\"0 " << top_site_y
    << " 0\" type=\"sphere\" size=\"0.01\" group=\"5\"/>\n"
    << "      <body name=\"button_" << i << "\">\n"
    << "        <inertial pos=\"0 -0.0774 0\" mass=\"0.01\" diaginertia=\"0.001 0.001 0.001\"/>\n"
    << "        <joint name=\"buttonbox_joint_" << i
    << "\" type=\"slide\" pos=\"0 0 0\" axis=\"0 -1 0\" limited=\"true\" range=\"-0.024 0\" "
       "stiffness=\"0.5\" springref=\"0.5\" damping=\"1\" armature=\"0.001\"/>\n";
  const std::string up = AxisQuat('x', 1.57);
  x << "        <geom type=\"cylinder\" pos=\"0 -0.0512 0\" quat=\"" << up
    << "\" size=\"0.0084 0.0156\" " << kCol << "/>\n"
    << "        <geom type=\"cylinder\" pos=\"0 -0.0664 0\" quat=\"" << up
    << "\" size=\"0.0172 0.0032\" " << kCol << "/>\n"
    << "        <geom type=\"cylinder\" pos=\"0 -0.0732 0\" quat=\"" << up
    << "\" size=\"0.0172 0.0044\" " << kCol << "/>\n"
    << "      </body>\n"
    << "    </body>\n";
}

// The drawer: a static case (turned by 3.14 about z, so the drawer's +y slide is world -y) and
// the drawer on `drawer_slide` (damping 2, frictionloss 2; the scene's lock raises the damping).
// The target site hangs off a joint-less copy of the drawer's frame; the env moves it to the
// target q (site y = q), as OGBench does.
void Drawer(std::ostringstream& x) {
  x << "    <body name=\"drawer_base\" pos=\"0.33 -0.42 0.084\" quat=\"" << AxisQuat('z', 3.14)
    << "\">\n"
    << "      <geom type=\"box\" pos=\"-0.11 0 0\" size=\"0.008 0.1 0.084\" " << kCol << "/>\n"
    << "      <geom type=\"box\" pos=\"0.11 0 0\" size=\"0.008 0.1 0.084\" " << kCol << "/>\n"
    << "      <geom type=\"box\" pos=\"0 0.092 -0.008\" size=\"0.102 0.008 0.076\" " << kCol
    << "/>\n"
    << "      <geom type=\"box\" pos=\"0 -0.008 -0.07\" size=\"0.102 0.092 0.014\" " << kCol
    << "/>\n"
    << "      <geom type=\"box\" pos=\"0 0 0.076\" size=\"0.102 0.1 0.008\" " << kCol << "/>\n"
    << "      <body name=\"drawer_link_virtual\" pos=\"0 -0.01 0.006\">\n"
    << "        <body name=\"drawer_link_virtual_handle\" pos=\"0 -0.17 -0.01\">\n"
    << "          <site name=\"drawer_handle_center_target\" pos=\"0 0 0.0001\" type=\"sphere\" "
       "size=\"0.01\" group=\"5\"/>\n"
    << "        </body>\n"
    << "      </body>\n"
    << "      <body name=\"drawer_link\" pos=\"0 -0.01 0.006\">\n"
    // MuJoCo 2.2.2's inertia of OGBench's drawer from all its geoms, the visual meshes included
    // (inertiagrouprange 1 5): 4.124 kg, mostly the case and handle meshes.
    << "        <inertial pos=\"-3.55544121008e-13 -0.00895123564922 -0.00502815976669\" "
       "quat=\"0.504072238793 0.495891822295 -0.495894280595 0.504074737646\" "
       "mass=\"4.12406160994\" "
       "diaginertia=\"0.0283444714929 0.0184186290495 0.0169965052204\"/>\n"
    << "        <site name=\"drawer_handle_center\" pos=\"0 -0.17 -0.01\" type=\"sphere\" "
       "size=\"0.01\" group=\"5\"/>\n"
    << "        <joint name=\"drawer_slide\" type=\"slide\" pos=\"0 0 0\" axis=\"0 1 0\" "
       "limited=\"true\" range=\"-0.16 0\" damping=\"2\" frictionloss=\"2\" armature=\"0.001\"/>\n"
    << "        <geom type=\"box\" pos=\"0 -0.082 0.008\" size=\"0.1 0.008 0.052\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"0 0.082 0.008\" size=\"0.1 0.008 0.052\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.092 0 0.008\" size=\"0.008 0.074 0.052\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"0.092 0 0.008\" size=\"0.008 0.074 0.052\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"0 0 -0.052\" size=\"0.1 0.09 0.008\" " << kCol
    << "/>\n"
    // The handle: two posts and a bar.
    << "        <geom type=\"capsule\" pos=\"-0.05 -0.12 0\" quat=\"" << AxisQuat('x', 1.571)
    << "\" size=\"0.009 0.03\" " << kCol << "/>\n"
    << "        <geom type=\"capsule\" pos=\"0 -0.15 0\" quat=\"" << AxisQuat('y', 1.57)
    << "\" size=\"0.009 0.05\" " << kCol << "/>\n"
    << "        <geom type=\"capsule\" pos=\"0.05 -0.12 0\" quat=\"" << AxisQuat('x', 1.57)
    << "\" size=\"0.009 0.03\" " << kCol << "/>\n"
    << "      </body>\n"
    << "    </body>\n";
}

// The window: a static frame with a fixed pane (windowb_b) and the sliding pane (windowb_a) on
// `window_slide` along +x (damping 2, frictionloss 2). The handle's collision is the pane's
// cylinders and capsules (OGBench draws them twice, once as visual geoms; only the collision
// copy is here). Target site as the drawer's (site x = q).
void Window(std::ostringstream& x) {
  const std::string handle_yaw = AxisQuat('z', 1.57);
  const std::string up = AxisQuat('x', 1.57);
  x << "    <body name=\"window\" pos=\"0.3 0.3 0.202\">\n"
    << "      <geom type=\"box\" pos=\"-0.216 0 0\" size=\"0.015 0.03 0.181\" " << kCol << "/>\n"
    << "      <geom type=\"box\" pos=\"0 0 -0.192\" size=\"0.25 0.06 0.01\" " << kCol << "/>\n"
    << "      <geom type=\"box\" pos=\"0.216 0 0\" size=\"0.015 0.03 0.181\" " << kCol << "/>\n"
    << "      <geom type=\"box\" pos=\"0 0 -0.166\" size=\"0.201 0.03 0.015\" " << kCol << "/>\n"
    << "      <geom type=\"box\" pos=\"0 0 0.166\" size=\"0.201 0.03 0.015\" " << kCol << "/>\n"
    << "      <body name=\"windowb_a_virtual_handle\" pos=\"-0.014 -0.075 0.035\">\n"
    << "        <site name=\"window_handle_center_target\" pos=\"0 0 0.0001\" quat=\"" << handle_yaw
    << "\" type=\"sphere\" size=\"0.01\" group=\"5\"/>\n"
    << "      </body>\n"
    << "      <body name=\"windowb_a\">\n"
    // MuJoCo 2.2.2's inertia of OGBench's pane from all its geoms, the visual handle and frame
    // meshes included (inertiagrouprange 1 5): 2.022 kg.
    << "        <inertial pos=\"-0.0943257841253 -0.0167557418959 1.66691512286e-07\" "
       "quat=\"0.730016943526 5.42333784007e-07 -5.79303518281e-07 0.683429046913\" "
       "mass=\"2.02183614544\" "
       "diaginertia=\"0.0247062692103 0.0168755934265 0.00875511119199\"/>\n"
    << "        <site name=\"window_handle_center\" pos=\"-0.014 -0.075 0.035\" quat=\""
    << handle_yaw << "\" type=\"sphere\" size=\"0.01\" group=\"5\"/>\n"
    << "        <joint name=\"window_slide\" type=\"slide\" pos=\"0 0 0\" axis=\"1 0 0\" "
       "limited=\"true\" range=\"0 0.2\" damping=\"2\" frictionloss=\"2\" armature=\"0.001\"/>\n"
    << "        <geom type=\"cylinder\" pos=\"-0.014 -0.028 0.045\" quat=\"" << up
    << "\" size=\"0.012 0.003\" " << kCol << "/>\n"
    << "        <geom type=\"cylinder\" pos=\"-0.014 -0.028 -0.045\" quat=\"" << up
    << "\" size=\"0.012 0.003\" " << kCol << "/>\n"
    << "        <geom type=\"capsule\" pos=\"-0.014 -0.06 0.045\" quat=\"" << up
    << "\" size=\"0.008 0.035\" " << kCol << "/>\n"
    << "        <geom type=\"capsule\" pos=\"-0.014 -0.06 -0.045\" quat=\"" << up
    << "\" size=\"0.008 0.035\" " << kCol << "/>\n"
    << "        <geom type=\"capsule\" pos=\"-0.014 -0.095 0\" size=\"0.008 0.045\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.014 -0.013 0\" size=\"0.014 0.012 0.15\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.19 -0.013 0\" size=\"0.01 0.012 0.15\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.104 -0.013 0.14\" size=\"0.076 0.012 0.01\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.104 -0.013 -0.14\" size=\"0.076 0.012 0.01\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.104 -0.018 0\" size=\"0.076 0.001 0.13\" " << kCol
    << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.104 -0.022 0\" size=\"0.076 0.003 0.005\" " << kCol
    << "/>\n"
    << "      </body>\n"
    << "      <body name=\"windowb_b\" pos=\"0.1 0.013 0\">\n"
    << "        <geom type=\"box\" pos=\"0 0 -0.14\" size=\"0.08 0.012 0.01\" " << kCol << "/>\n"
    << "        <geom type=\"box\" pos=\"0 0 0.14\" size=\"0.08 0.012 0.01\" " << kCol << "/>\n"
    << "        <geom type=\"box\" pos=\"0 -0.005 0\" size=\"0.08 0.001 0.13\" " << kCol << "/>\n"
    << "        <geom type=\"box\" pos=\"0 -0.009 0\" size=\"0.08 0.003 0.005\" " << kCol << "/>\n"
    << "        <geom type=\"box\" pos=\"-0.09 0 0\" size=\"0.01 0.012 0.15\" " << kCol << "/>\n"
    << "        <geom type=\"box\" pos=\"0.09 0 0\" size=\"0.01 0.012 0.15\" " << kCol << "/>\n"
    << "      </body>\n"
    << "    </body>\n";
}

}  // namespace

double PuzzleButtonX(int rows, int r) { return 0.425 - 0.05 * (rows - 1) + kPuzzleSpacing * r; }
double PuzzleButtonY(int cols, int c) { return -0.05 * (cols - 1) + kPuzzleSpacing * c; }

std::string SceneObjectsMjcf() {
  std::ostringstream x;
  x.precision(12);
  // Upstream's second button has its top site 4.2 mm lower than the first (buttons.xml); the
  // play oracle presses to that site, so the difference is kept.
  Button(x, 0, 0.58, -0.05, -0.0774);
  Button(x, 1, 0.58, 0.05, -0.0732);
  Drawer(x);
  Window(x);
  return x.str();
}

std::string PuzzleButtonsMjcf(int rows, int cols) {
  DFC_CHECK(rows >= 1 && rows <= 4 && cols >= 1 && cols <= 4)
      << "puzzle grid " << rows << "x" << cols << " (rows and cols in 1..4)";
  std::ostringstream x;
  x.precision(12);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      Button(x, r * cols + c, PuzzleButtonX(rows, r), PuzzleButtonY(cols, c), -0.0774);
    }
  }
  return x.str();
}

std::string ManipObjectsMjcf(const tasks::ManipLayout& layout) {
  switch (layout.family) {
    case tasks::ManipFamily::kScene:
      return SceneObjectsMjcf();
    case tasks::ManipFamily::kPuzzle:
      return PuzzleButtonsMjcf(layout.puzzle_rows, layout.puzzle_cols);
    case tasks::ManipFamily::kCube:
      break;
  }
  return "";
}

}  // namespace dfc::actor
