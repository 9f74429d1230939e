#include "actor/envs/manip_robot_mjcf.h"

#include <sstream>

namespace dfc::actor {
namespace {

// The arm's actuators: OGBench writes kp into gainprm[0] and -biasprm[1] after compiling; kd stays
// the XML's biasprm[2] (its gainprm[2] write has no effect with gaintype fixed). We write the
// effective values directly. Torque = kp (ctrl - q) - kd q', clamped to +-150 / +-28.
void ArmActuators(std::ostringstream& x) {
  const char* names[kArmJoints] = {"shoulder_pan", "shoulder_lift", "elbow",
                                   "wrist_1",      "wrist_2",       "wrist_3"};
  for (int j = 0; j < kArmJoints; ++j) {
    const bool big = j < 3;
    const char* range = j == 2 ? "-3.1415 3.1415" : "-6.2831 6.2831";
    x << "    <general name=\"" << names[j] << "\" joint=\"" << names[j]
      << "_joint\" gaintype=\"fixed\" biastype=\"affine\" gainprm=\"" << kArmKp[j]
      << "\" biasprm=\"0 " << -kArmKp[j] << " " << -kArmKd[j] << "\" forcerange=\""
      << (big ? "-150 150" : "-28 28") << "\" ctrlrange=\"" << range << "\"/>\n";
  }
}

// The UR5e's kinematic chain from its base body to wrist_3_link (open: the caller closes the
// bodies after adding what hangs from wrist_3). Capsules are OGBench's collision capsules
// (class ur5e_col: group 3, contype = conaffinity = 1); the meshes are visual only and dropped.
void ArmChain(std::ostringstream& x) {
  x << "    <body name=\"base\" quat=\"1 0 0 1\" childclass=\"ur5e\">\n"
    << "      <inertial mass=\"4.0\" pos=\"0 0 0\" diaginertia=\"0.00443333156 0.00443333156 "
       "0.0072\"/>\n"
    << "      <body name=\"shoulder_link\" pos=\"0 0 0.163\">\n"
    << "        <inertial mass=\"3.7\" pos=\"0 0 0\" diaginertia=\"0.0102675 0.0102675 "
       "0.00666\"/>\n"
    << "        <joint name=\"shoulder_pan_joint\" axis=\"0 0 1\"/>\n"
    << "        <geom class=\"ur5e_col\" size=\"0.06 0.06\" pos=\"0 0 -0.04\"/>\n"
    << "        <body name=\"upper_arm_link\" pos=\"0 0.138 0\" quat=\"1 0 1 0\">\n"
    << "          <inertial mass=\"8.393\" pos=\"0 0 0.2125\" diaginertia=\"0.133886 0.133886 "
       "0.0151074\"/>\n"
    << "          <joint name=\"shoulder_lift_joint\"/>\n"
    << "          <geom class=\"ur5e_col\" size=\"0.06 0.06\" pos=\"0 -0.04 0\" quat=\"1 1 0 "
       "0\"/>\n"
    << "          <geom class=\"ur5e_col\" size=\"0.05 0.2\" pos=\"0 0 0.2\"/>\n"
    << "          <body name=\"forearm_link\" pos=\"0 -0.131 0.425\">\n"
    << "            <inertial mass=\"2.275\" pos=\"0 0 0.196\" diaginertia=\"0.0311796 0.0311796 "
       "0.004095\"/>\n"
    << "            <joint name=\"elbow_joint\" range=\"-3.1415 3.1415\"/>\n"
    << "            <geom class=\"ur5e_col\" size=\"0.055 0.06\" pos=\"0 0.08 0\" quat=\"1 1 0 "
       "0\"/>\n"
    << "            <geom class=\"ur5e_col\" size=\"0.038 0.19\" pos=\"0 0 0.2\"/>\n"
    << "            <body name=\"wrist_1_link\" pos=\"0 0 0.392\" quat=\"1 0 1 0\">\n"
    << "              <inertial mass=\"1.219\" pos=\"0 0.127 0\" diaginertia=\"0.0025599 0.0025599 "
       "0.0021942\"/>\n"
    << "              <joint name=\"wrist_1_joint\"/>\n"
    << "              <geom class=\"ur5e_col\" size=\"0.04 0.07\" pos=\"0 0.05 0\" quat=\"1 1 0 "
       "0\"/>\n"
    << "              <body name=\"wrist_2_link\" pos=\"0 0.127 0\">\n"
    << "                <inertial mass=\"1.219\" pos=\"0 0 0.1\" diaginertia=\"0.0025599 0.0025599 "
       "0.0021942\"/>\n"
    << "                <joint name=\"wrist_2_joint\" axis=\"0 0 1\"/>\n"
    << "                <geom class=\"ur5e_col\" size=\"0.04 0.06\" pos=\"0 0 0.04\"/>\n"
    << "                <geom class=\"ur5e_col\" size=\"0.04 0.04\" pos=\"0 0.02 0.1\" "
       "quat=\"1 1 0 0\"/>\n"
    << "                <body name=\"wrist_3_link\" pos=\"0 0 0.1\">\n"
    << "                  <inertial mass=\"0.1889\" pos=\"0 0.0771683 0\" quat=\"1 0 0 1\" "
       "diaginertia=\"0.000132134 9.90863e-05 9.90863e-05\"/>\n"
    << "                  <joint name=\"wrist_3_joint\"/>\n"
    << "                  <geom class=\"ur5e_col\" type=\"cylinder\" size=\"0.04 0.02\" "
       "pos=\"0 0.08 0\" quat=\"1 1 0 0\"/>\n"
    // The flange frame: the gripper's mount and the IK's target.
    << "                  <site name=\"attachment_site\" pos=\"0 0.1 0\" quat=\"-1 1 0 0\" "
       "size=\"0.001\"/>\n";
}

void CloseArmChain(std::ostringstream& x) {
  x << "                </body>\n"
    << "              </body>\n"
    << "            </body>\n"
    << "          </body>\n"
    << "        </body>\n"
    << "      </body>\n"
    << "    </body>\n";
}

void ArmDefaults(std::ostringstream& x) {
  x << "    <default class=\"ur5e\">\n"
    << "      <joint axis=\"0 1 0\" range=\"-6.28319 6.28319\" armature=\"0.1\"/>\n"
    << "      <site group=\"4\"/>\n"
    << "      <default class=\"ur5e_col\">\n"
    << "        <geom type=\"capsule\" group=\"3\" contype=\"1\" conaffinity=\"1\"/>\n"
    << "      </default>\n"
    << "    </default>\n";
}

// One finger's four-bar linkage (driver + coupler; spring link + follower + pad), right (+y) or
// left (mirrored: rotated by pi about z). The link collision meshes become boxes: each is the
// oriented bounding box of the link's mesh in its body frame (principal axes of the vertices),
// measured once from the published meshes; the pads are the published boxes. Inertials are the
// published ones.
void Finger(std::ostringstream& x, const char* side, bool left) {
  const std::string s(side);
  const char* y = left ? "-0.0306011" : "0.0306011";
  const char* sy = left ? "-0.0132" : "0.0132";
  const char* mirror = left ? " quat=\"0 0 0 1\"" : "";
  x << "          <body name=\"" << s << "_driver\" pos=\"0 " << y << " 0.054904\"" << mirror
    << ">\n"
    << "            <inertial mass=\"0.00899563\" pos=\"0 0.0177547 0.00107314\" "
       "quat=\"0.681301 0.732003 0 0\" diaginertia=\"1.72352e-06 1.60906e-06 3.22006e-07\"/>\n"
    << "            <joint name=\"" << s << "_driver_joint\" class=\"g_driver\"/>\n"
    << "            <geom class=\"g_col\" type=\"box\" size=\"0.02291 0.01125 0.012\" "
       "pos=\"0 0.01559 0.00218\" quat=\"0.5155 0.48401 0.5155 0.48401\"/>\n"
    << "            <body name=\"" << s << "_coupler\" pos=\"0 0.0315 -0.0041\">\n"
    << "              <inertial mass=\"0.0140974\" pos=\"0 0.00301209 0.0232175\" "
       "quat=\"0.705636 -0.0455904 0.0455904 0.705636\" "
       "diaginertia=\"4.16206e-06 3.52216e-06 8.88131e-07\"/>\n"
    << "              <joint name=\"" << s << "_coupler_joint\" class=\"g_coupler\"/>\n"
    << "              <geom class=\"g_col\" type=\"box\" size=\"0.02976 0.0135 0.006\" "
       "pos=\"0 0.00306 0.02356\" quat=\"0.5312 0.46672 -0.46672 0.5312\"/>\n"
    << "            </body>\n"
    << "          </body>\n"
    << "          <body name=\"" << s << "_spring_link\" pos=\"0 " << sy << " 0.0609\"" << mirror
    << ">\n"
    << "            <inertial mass=\"0.0221642\" pos=\"-8.65005e-09 0.0181624 0.0212658\" "
       "quat=\"0.663403 -0.244737 0.244737 0.663403\" "
       "diaginertia=\"8.96853e-06 6.71733e-06 2.63931e-06\"/>\n"
    << "            <joint name=\"" << s << "_spring_link_joint\" class=\"g_spring_link\"/>\n"
    << "            <geom class=\"g_col\" type=\"box\" size=\"0.03458 0.0195 0.006\" "
       "pos=\"0 0.01856 0.02173\" quat=\"0.64214 0.29607 -0.29602 0.64216\"/>\n"
    << "            <body name=\"" << s << "_follower\" pos=\"0 0.055 0.0375\">\n"
    << "              <inertial mass=\"0.0125222\" pos=\"0 -0.011046 0.0124786\" "
       "quat=\"1 0.1664 0 0\" diaginertia=\"2.67415e-06 2.4559e-06 6.02031e-07\"/>\n"
    << "              <joint name=\"" << s
    << "_follower_joint\" class=\"g_follower\"/>\n"
    // The follower's box is its mesh's axis-aligned extent instead: an oriented box's corners
    // would stand proud of the pads, and the fingers must meet pad to pad.
    << "              <geom class=\"g_col\" type=\"box\" size=\"0.0075 0.01495 0.025255\" "
       "pos=\"0 -0.00895 0.019255\"/>\n"
    << "              <body name=\"" << s << "_pad\" pos=\"0 -0.0189 0.01352\">\n"
    << "                <inertial mass=\"0.0035\" pos=\"0 -0.0025 0.0185\" "
    << (left ? "quat=\"1 0 0 1\"" : "quat=\"0.707107 0 0 0.707107\"")
    << " diaginertia=\"4.73958e-07 3.64583e-07 1.23958e-07\"/>\n"
    << "                <geom name=\"" << s
    << "_pad1\" class=\"g_pad\" pos=\"0 -0.0026 0.028125\" "
       "friction=\"0.7\"/>\n"
    << "                <geom name=\"" << s
    << "_pad2\" class=\"g_pad\" pos=\"0 -0.0026 0.009375\" "
       "friction=\"0.6\"/>\n"
    // The silicone pad is a visual mesh; its mass (from the mesh, as the published model
    // computes it) is kept as an inertial.
    << "                <body name=\"" << s << "_silicone_pad\">\n"
    << "                  <inertial mass=\"0.00129266804\" pos=\"0 -0.0058 0.0185174\" "
       "quat=\"0.707107 0 0 0.707107\" "
       "diaginertia=\"1.99240854e-07 1.4837172e-07 5.1420673e-08\"/>\n"
    << "                </body>\n"
    << "              </body>\n"
    << "            </body>\n"
    << "          </body>\n";
}

}  // namespace

std::string ManipOptionsMjcf() {
  std::ostringstream x;
  // implicit: MuJoCo 2.2.2 has no implicitfast (OGBench's); implicit is the closest (velocity-
  // implicit actuator kv and damping), Euler would treat the wrists' kv explicitly.
  x << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "  <option timestep=\"" << kManipTimestep
    << "\" integrator=\"implicit\" cone=\"elliptic\" impratio=\"10\"/>\n";
  return x.str();
}

RobotMjcf ManipRobotMjcf() {
  RobotMjcf r;
  {
    std::ostringstream x;
    ArmDefaults(x);
    x << "    <default class=\"g2f85\">\n"
      << "      <joint axis=\"1 0 0\"/>\n"
      << "      <default class=\"g_driver\">\n"
      << "        <joint range=\"0 0.8\" armature=\"0.005\" damping=\"0.1\" "
         "solimplimit=\"0.95 0.99 0.001\" solreflimit=\"0.005 1\"/>\n"
      << "      </default>\n"
      << "      <default class=\"g_follower\">\n"
      << "        <joint range=\"-0.872664 0.872664\" armature=\"0.001\" pos=\"0 -0.018 0.0065\" "
         "solimplimit=\"0.95 0.99 0.001\" solreflimit=\"0.005 1\"/>\n"
      << "      </default>\n"
      // springref 2.62 lies outside the range: a constant opening bias, as published.
      << "      <default class=\"g_spring_link\">\n"
      << "        <joint range=\"-0.29670597283 0.8\" armature=\"0.001\" stiffness=\"0.05\" "
         "springref=\"2.62\" damping=\"0.00125\"/>\n"
      << "      </default>\n"
      << "      <default class=\"g_coupler\">\n"
      << "        <joint range=\"-1.57 0\" armature=\"0.001\" solimplimit=\"0.95 0.99 0.001\" "
         "solreflimit=\"0.005 1\"/>\n"
      << "      </default>\n"
      << "      <default class=\"g_col\">\n"
      << "        <geom group=\"3\" contype=\"1\" conaffinity=\"1\"/>\n"
      << "      </default>\n"
      // The pads: priority 1, so pad contacts take the pads' friction, solref and solimp.
      << "      <default class=\"g_pad\">\n"
      << "        <geom type=\"box\" mass=\"0\" size=\"0.011 0.004 0.009375\" group=\"3\" "
         "contype=\"1\" conaffinity=\"1\" solimp=\"0.95 0.99 0.001\" solref=\"0.004 1\" "
         "priority=\"1\"/>\n"
      << "      </default>\n"
      << "    </default>\n";
    r.defaults = x.str();
  }
  {
    std::ostringstream x;
    ArmChain(x);
    // The gripper hangs from the flange frame (the attachment site's pose).
    x << "      <body name=\"gripper_mount\" pos=\"0 0.1 0\" quat=\"-1 1 0 0\" "
         "childclass=\"g2f85\">\n"
      << "      <body name=\"gripper_base_mount\" pos=\"0 0 0.007\">\n"
      // No inertial is published for the mount: the mass and inertia its meshes give.
      << "        <inertial mass=\"0.0958352434\" pos=\"-0.000360584 8.53628e-05 -5.91994e-05\" "
         "quat=\"-0.000512869 0.7061 0.000532942 0.708112\" "
         "diaginertia=\"6.53874542e-05 3.42442754e-05 3.33319894e-05\"/>\n"
      << "        <geom class=\"g_col\" type=\"cylinder\" size=\"0.0375 0.007\"/>\n"
      << "        <body name=\"gripper_base\" pos=\"0 0 0.0038\" quat=\"1 0 0 -1\">\n"
      << "          <inertial mass=\"0.777441\" pos=\"0 -2.70394e-05 0.0354675\" "
         "quat=\"1 -0.00152849 0 0\" diaginertia=\"0.000260285 0.000225381 0.000152708\"/>\n"
      << "          <geom class=\"g_col\" type=\"box\" size=\"0.0375 0.0424 0.047\" "
         "pos=\"0 0 0.043\"/>\n"
      << "          <site name=\"pinch\" pos=\"0 0 0.145\" size=\"0.005\" group=\"5\"/>\n";
    Finger(x, "right", false);
    Finger(x, "left", true);
    x << "        </body>\n"
      << "      </body>\n"
      << "      </body>\n";
    CloseArmChain(x);
    r.body = x.str();
  }
  r.tendon =
      "    <fixed name=\"split\">\n"
      "      <joint joint=\"right_driver_joint\" coef=\"0.5\"/>\n"
      "      <joint joint=\"left_driver_joint\" coef=\"0.5\"/>\n"
      "    </fixed>\n";
  r.equality =
      "    <connect anchor=\"0 0 0\" body1=\"right_follower\" body2=\"right_coupler\" "
      "solimp=\"0.95 0.99 0.001\" solref=\"0.005 1\"/>\n"
      "    <connect anchor=\"0 0 0\" body1=\"left_follower\" body2=\"left_coupler\" "
      "solimp=\"0.95 0.99 0.001\" solref=\"0.005 1\"/>\n"
      "    <joint joint1=\"right_driver_joint\" joint2=\"left_driver_joint\" "
      "polycoef=\"0 1 0 0 0\" solimp=\"0.95 0.99 0.001\" solref=\"0.005 1\"/>\n";
  r.contact =
      "    <exclude body1=\"gripper_base\" body2=\"left_driver\"/>\n"
      "    <exclude body1=\"gripper_base\" body2=\"right_driver\"/>\n"
      "    <exclude body1=\"gripper_base\" body2=\"left_spring_link\"/>\n"
      "    <exclude body1=\"gripper_base\" body2=\"right_spring_link\"/>\n"
      "    <exclude body1=\"right_coupler\" body2=\"right_follower\"/>\n"
      "    <exclude body1=\"left_coupler\" body2=\"left_follower\"/>\n"
      // Ours: these links never touch in the published model over the driver's whole range
      // (its convex meshes are slimmer than our boxes), so their boxes must not either.
      "    <exclude body1=\"right_driver\" body2=\"right_spring_link\"/>\n"
      "    <exclude body1=\"left_driver\" body2=\"left_spring_link\"/>\n"
      "    <exclude body1=\"gripper_base\" body2=\"right_coupler\"/>\n"
      "    <exclude body1=\"gripper_base\" body2=\"left_coupler\"/>\n";
  {
    std::ostringstream x;
    ArmActuators(x);
    // 0.3137255 = 100 * 0.8 / 255: ctrl 0..255 maps onto the driver's 0..0.8 with kp 100, kd 10.
    x << "    <general name=\"fingers_actuator\" tendon=\"split\" forcerange=\"-5 5\" "
         "ctrlrange=\"0 255\" gainprm=\"0.3137255 0 0\" biasprm=\"0 -100 -10\" "
         "biastype=\"affine\"/>\n";
    r.actuator = x.str();
  }
  return r;
}

std::string Ur5eArmMjcf() {
  std::ostringstream x;
  x << "<mujoco model=\"ur5e_arm\">\n" << ManipOptionsMjcf() << "  <default>\n";
  ArmDefaults(x);
  x << "  </default>\n  <worldbody>\n";
  ArmChain(x);
  CloseArmChain(x);
  x << "  </worldbody>\n  <actuator>\n";
  ArmActuators(x);
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

}  // namespace dfc::actor
