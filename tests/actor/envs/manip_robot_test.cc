// The UR5e + Robotiq 2F-85 (actor/envs/manip_robot_mjcf.h), its IK (ur5e_ik.h) and its gripper
// against the published numbers (docs/tasks.md, "The manipulation robot"): MuJoCo's masses and
// inertias of our model; forward kinematics of the home pose against the body positions of
// OGBench's own model compiled with MuJoCo 2.2.2 and against the UR5e's DH parameters; which way
// each actuator drives its joint; IK on the arm-only model; the gripper closing on nothing.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <string>

#include "actor/envs/arm_controller.h"
#include "actor/envs/manip_mjcf.h"
#include "actor/envs/manip_robot_mjcf.h"
#include "actor/envs/mujoco_model.h"
#include "actor/envs/ur5e_ik.h"
#include "common/rng.h"
#include "common/tasks/manip_tasks.h"
#include "tests/support/alloc_counter.h"

namespace dfc::actor {
namespace {

SharedModel Compile(const std::string& xml, const std::string& name) {
  auto model = CompileMjcf(xml, name);
  EXPECT_TRUE(model.ok()) << model.status().message();
  return model.ok() ? *model : nullptr;
}

SharedModel CubeSingleModel() {
  return Compile(ManipMjcf(*tasks::FindManipLayout("cube-single"), ""), "cube-single");
}

SharedModel ArmModel() { return Compile(Ur5eArmMjcf(), "ur5e-arm"); }

int Body(const mjModel* m, const char* name) {
  const int b = mj_name2id(m, mjOBJ_BODY, name);
  EXPECT_GE(b, 0) << name;
  return b;
}

TEST(ManipRobotModelTest, OptionsAndLayoutAreOgbenchs) {
  const SharedModel model = CubeSingleModel();
  ASSERT_TRUE(model);
  const mjModel* m = model.get();
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.002);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);  // 2.2.2 has no implicitfast
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_DOUBLE_EQ(m->opt.impratio, 10);
  EXPECT_EQ(m->nq, 21);
  EXPECT_EQ(m->nv, 20);
  EXPECT_EQ(m->nu, 7);
  EXPECT_EQ(m->ntendon, 1);
  EXPECT_EQ(m->neq, 3);
  EXPECT_EQ(m->nexclude, 10);  // the published 6 + 4 for our coarser link boxes
  // qpos order: arm 0-5, then r_driver, r_coupler, r_spring, r_follower, the left four, cubes.
  const char* joints[] = {
      "shoulder_pan_joint",     "shoulder_lift_joint", "elbow_joint",
      "wrist_1_joint",          "wrist_2_joint",       "wrist_3_joint",
      "right_driver_joint",     "right_coupler_joint", "right_spring_link_joint",
      "right_follower_joint",   "left_driver_joint",   "left_coupler_joint",
      "left_spring_link_joint", "left_follower_joint", "object_joint_0"};
  for (int i = 0; i < 15; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, joints[i]);
    ASSERT_GE(j, 0) << joints[i];
    EXPECT_EQ(m->jnt_qposadr[j], i) << joints[i];
  }
  // The arm's effective PD gains (OGBench's after its post-compile changes): gain kp, bias
  // (0, -kp, -kd).
  const double kp[6] = {4500, 4500, 4500, 2000, 2000, 500};
  const double kd[6] = {400, 400, 400, 100, 100, 100};
  for (int a = 0; a < 6; ++a) {
    EXPECT_EQ(m->actuator_gaintype[a], mjGAIN_FIXED);
    EXPECT_EQ(m->actuator_biastype[a], mjBIAS_AFFINE);
    EXPECT_DOUBLE_EQ(m->actuator_gainprm[mjNGAIN * a], kp[a]) << a;
    EXPECT_DOUBLE_EQ(m->actuator_biasprm[mjNBIAS * a + 1], -kp[a]) << a;
    EXPECT_DOUBLE_EQ(m->actuator_biasprm[mjNBIAS * a + 2], -kd[a]) << a;
    EXPECT_DOUBLE_EQ(m->actuator_forcerange[2 * a + 1], a < 3 ? 150 : 28) << a;
  }
  EXPECT_EQ(m->actuator_trntype[6], mjTRN_TENDON);
  EXPECT_NEAR(m->actuator_gainprm[mjNGAIN * 6], 0.3137255, 1e-9);
  EXPECT_DOUBLE_EQ(m->actuator_biasprm[mjNBIAS * 6 + 1], -100);
  EXPECT_DOUBLE_EQ(m->actuator_biasprm[mjNBIAS * 6 + 2], -10);
  EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * 6 + 1], 255);
}

TEST(ManipRobotModelTest, MassesAndInertiasAreThePublishedOnes) {
  const SharedModel model = CubeSingleModel();
  ASSERT_TRUE(model);
  const mjModel* m = model.get();
  struct Row {
    const char* body;
    double mass, i0, i1, i2;
  };
  // The note's tables (OGBench's UR5e and 2F-85; the mount and silicone pads from their meshes).
  const Row rows[] = {
      {"base", 4.0, 0.00443333156, 0.00443333156, 0.0072},
      {"shoulder_link", 3.7, 0.0102675, 0.0102675, 0.00666},
      {"upper_arm_link", 8.393, 0.133886, 0.133886, 0.0151074},
      {"forearm_link", 2.275, 0.0311796, 0.0311796, 0.004095},
      {"wrist_1_link", 1.219, 0.0025599, 0.0025599, 0.0021942},
      {"wrist_2_link", 1.219, 0.0025599, 0.0025599, 0.0021942},
      {"wrist_3_link", 0.1889, 0.000132134, 9.90863e-5, 9.90863e-5},
      {"gripper_base_mount", 0.0958352, 6.53875e-5, 3.42443e-5, 3.3332e-5},
      {"gripper_base", 0.777441, 2.60285e-4, 2.25381e-4, 1.52708e-4},
      {"right_driver", 0.00899563, 1.72352e-6, 1.60906e-6, 3.22006e-7},
      {"left_driver", 0.00899563, 1.72352e-6, 1.60906e-6, 3.22006e-7},
      {"right_coupler", 0.0140974, 4.16206e-6, 3.52216e-6, 8.88131e-7},
      {"right_spring_link", 0.0221642, 8.96853e-6, 6.71733e-6, 2.63931e-6},
      {"left_spring_link", 0.0221642, 8.96853e-6, 6.71733e-6, 2.63931e-6},
      {"right_follower", 0.0125222, 2.67415e-6, 2.4559e-6, 6.02031e-7},
      {"right_pad", 0.0035, 4.73958e-7, 3.64583e-7, 1.23958e-7},
      {"left_pad", 0.0035, 4.73958e-7, 3.64583e-7, 1.23958e-7},
      {"right_silicone_pad", 0.00129267, 1.99241e-7, 1.48372e-7, 5.14207e-8},
  };
  for (const Row& r : rows) {
    const int b = Body(m, r.body);
    ASSERT_GE(b, 0);
    EXPECT_NEAR(m->body_mass[b], r.mass, 2e-6 * r.mass) << r.body;
    EXPECT_NEAR(m->body_inertia[3 * b + 0], r.i0, 1e-5 * r.i0) << r.body;
    EXPECT_NEAR(m->body_inertia[3 * b + 1], r.i1, 1e-5 * r.i1) << r.body;
    EXPECT_NEAR(m->body_inertia[3 * b + 2], r.i2, 1e-5 * r.i2) << r.body;
  }
  // The cube: half 0.02, density 1240.
  EXPECT_NEAR(m->body_mass[Body(m, "object_0")], 0.07936, 1e-9);
  EXPECT_NEAR(m->body_inertia[3 * Body(m, "object_0")], 2.116e-5, 1e-8);
}

struct Expected {
  const char* name;
  double x, y, z;
};
// Home pose (-pi/2, -pi/2, pi/2, -pi/2, -pi/2, 0): world positions in OGBench's own model
// (ur5e.xml with 2f85.xml attached at attachment_site), compiled with MuJoCo 2.2.2.
constexpr Expected kHomeBodies[] = {
    {"shoulder_link", 0, 0, 0.163},
    {"upper_arm_link", 0, 0.138, 0.163},
    {"forearm_link", 0, 0.007, 0.588},
    {"wrist_1_link", 0.392, 0.007, 0.588},
    {"wrist_2_link", 0.392, 0.134, 0.588},
    {"wrist_3_link", 0.492, 0.134, 0.588},
    {"gripper_base_mount", 0.492, 0.134, 0.481},
    {"gripper_base", 0.492, 0.134, 0.4772},
    {"right_driver", 0.492, 0.1033989, 0.422296},
    {"right_coupler", 0.492, 0.0718989, 0.426396},
    {"right_spring_link", 0.492, 0.1208, 0.4163},
    {"right_follower", 0.492, 0.0658, 0.3788},
    {"right_pad", 0.492, 0.0847, 0.36528},
    {"left_driver", 0.492, 0.1646011, 0.422296},
    {"left_follower", 0.492, 0.2022, 0.3788},
    {"left_pad", 0.492, 0.1833, 0.36528},
};

TEST(ManipRobotModelTest, HomePoseMatchesOgbenchsModelAndTheDhParameters) {
  const SharedModel model = CubeSingleModel();
  ASSERT_TRUE(model);
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  for (int j = 0; j < 6; ++j) d->qpos[j] = kArmHome[j];
  mj_kinematics(m, d.get());
  for (const Expected& e : kHomeBodies) {
    const int b = Body(m, e.name);
    EXPECT_NEAR(d->xpos[3 * b + 0], e.x, 1e-9) << e.name;
    EXPECT_NEAR(d->xpos[3 * b + 1], e.y, 1e-9) << e.name;
    EXPECT_NEAR(d->xpos[3 * b + 2], e.z, 1e-9) << e.name;
  }
  const int pinch = mj_name2id(m, mjOBJ_SITE, kPinchSite);
  const int attach = mj_name2id(m, mjOBJ_SITE, kAttachmentSite);
  EXPECT_NEAR(d->site_xpos[3 * pinch + 0], 0.492, 1e-9);
  EXPECT_NEAR(d->site_xpos[3 * pinch + 1], 0.134, 1e-9);
  EXPECT_NEAR(d->site_xpos[3 * pinch + 2], 0.3322, 1e-9);
  // The gripper points down at home: the pinch frame's z axis is world -z.
  EXPECT_NEAR(d->site_xmat[9 * pinch + 8], -1, 1e-9);

  // The UR5e's published DH parameters (d1 .1625, a2 -.425, a3 -.3922, d4 .1333, d5 .0997,
  // d6 .0996): the tool flange. The DH base frame is the model's base body turned by pi about z,
  // i.e. world = Rz(-pi/2) DH.
  const double dh_d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double dh_a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double dh_alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  double t[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  for (int i = 0; i < 6; ++i) {
    const double c = std::cos(kArmHome[i]), s = std::sin(kArmHome[i]);
    const double ca = std::cos(dh_alpha[i]), sa = std::sin(dh_alpha[i]);
    const double a[16] = {c, -s * ca, s * sa, dh_a[i] * c, s, c * ca, -c * sa, dh_a[i] * s,
                          0, sa,      ca,     dh_d[i],     0, 0,      0,       1};
    double r[16];
    mju_mulMatMat(r, t, a, 4, 4, 4);
    mju_copy(t, r, 16);
  }
  const double flange[3] = {t[7], -t[3], t[11]};  // Rz(-pi/2) (x, y, z) = (y, -x, z)
  double err = 0;
  for (int k = 0; k < 3; ++k) err += std::pow(d->site_xpos[3 * attach + k] - flange[k], 2);
  EXPECT_LT(std::sqrt(err), 1e-3) << "flange " << flange[0] << " " << flange[1] << " " << flange[2];
}

// Holds the arm at ctrl = home (+ offset on one joint) for 0.2 s from the home pose.
std::array<double, 6> ArmAfter(const mjModel* m, int joint, double offset) {
  DataPtr d = MakeData(m);
  for (int j = 0; j < 6; ++j) {
    d->qpos[j] = kArmHome[j];
    d->ctrl[j] = kArmHome[j] + (j == joint ? offset : 0);
  }
  for (int s = 0; s < 100; ++s) mj_step(m, d.get());
  std::array<double, 6> q{};
  for (int j = 0; j < 6; ++j) q[j] = d->qpos[j];
  return q;
}

TEST(ManipRobotModelTest, EachActuatorDrivesItsJointTheWayItsCtrlSays) {
  const SharedModel model = CubeSingleModel();
  ASSERT_TRUE(model);
  const auto rest = ArmAfter(model.get(), -1, 0);  // gravity sag without an offset
  for (int j = 0; j < 6; ++j) {
    const auto up = ArmAfter(model.get(), j, 0.1);
    EXPECT_GT(up[j] - rest[j], 0.05) << "joint " << j;
    for (int k = 0; k < 6; ++k) {
      if (k != j) EXPECT_LT(std::abs(up[k] - rest[k]), 0.05) << "joint " << j << " moved " << k;
    }
  }
}

TEST(ManipRobotModelTest, GripperClosedOnNothingSettlesAtThePublishedOpening) {
  const SharedModel model = CubeSingleModel();
  ASSERT_TRUE(model);
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  for (int j = 0; j < 6; ++j) d->qpos[j] = d->ctrl[j] = kArmHome[j];
  d->ctrl[kGripperActuator] = 255;
  for (int s = 0; s < 500; ++s) mj_step(m, d.get());  // 1 s
  // OGBench's model in 2.2.2: driver 0.7824, opening 0.978, observation 3 x 0.978 = 2.93.
  const double driver = d->qpos[kRightDriverQpos];
  EXPECT_NEAR(driver, 0.782, 0.005);
  EXPECT_NEAR(3 * std::min(driver / 0.8, 1.0), 2.93, 0.02);
  // Both fingers alike (the joint equality).
  EXPECT_NEAR(d->qpos[10], driver, 1e-3);
  // Open again.
  d->ctrl[kGripperActuator] = 0;
  for (int s = 0; s < 500; ++s) mj_step(m, d.get());
  EXPECT_LT(d->qpos[kRightDriverQpos], 0.02);
}

// Targets by FK of random configurations near home (so they are reachable).
TEST(Ur5eIkTest, SolvesRandomReachableTargetsOnTheArmOnlyModel) {
  const SharedModel arm = ArmModel();
  ASSERT_TRUE(arm);
  Ur5eIk ik(arm);
  Rng rng(7);
  int converged = 0;
  double worst_pos = 0, worst_rot = 0;
  for (int n = 0; n < 200; ++n) {
    double q_true[6], seed[6];
    for (int j = 0; j < 6; ++j) {
      q_true[j] = kArmHome[j] + rng.Uniform(-0.5, 0.5);
      seed[j] = q_true[j] + rng.Uniform(-0.2, 0.2);  // the controller seeds from the current q
    }
    double pos[3], quat[4], q[6];
    ik.Fk(q_true, pos, quat);
    const Ur5eIk::Result r = ik.Solve(pos, quat, seed, q);
    converged += r.converged;
    double got_pos[3], got_quat[4];
    ik.Fk(q, got_pos, got_quat);
    double dp = 0;
    for (int k = 0; k < 3; ++k) dp += (got_pos[k] - pos[k]) * (got_pos[k] - pos[k]);
    double conj[4], diff[4], vel[3];
    mju_negQuat(conj, got_quat);
    mju_mulQuat(diff, quat, conj);
    mju_quat2Vel(vel, diff, 1);
    worst_pos = std::max(worst_pos, std::sqrt(dp));
    worst_rot = std::max(worst_rot, mju_norm3(vel));
  }
  EXPECT_LT(worst_pos, 1e-3);
  EXPECT_LT(worst_rot, 1e-2);
  EXPECT_GE(converged, 195);  // within 20 iterations to 1e-4
}

TEST(Ur5eIkTest, NoUpdateTurnsAJointByMoreThan45Degrees) {
  const SharedModel arm = ArmModel();
  ASSERT_TRUE(arm);
  Ur5eIk ik(arm);
  // A target 1.5 rad away on several joints: the first updates want more than 45 degrees.
  double q_far[6], pos[3], quat[4], q[6];
  for (int j = 0; j < 6; ++j) q_far[j] = kArmHome[j] + (j < 4 ? 1.5 : -1.5);
  ik.Fk(q_far, pos, quat);
  const Ur5eIk::Result r = ik.Solve(pos, quat, kArmHome.data(), q);
  EXPECT_NEAR(r.max_update, M_PI / 4, 1e-12);
  EXPECT_GT(r.iterations, 1);
}

TEST(Ur5eIkTest, SolveAllocatesNothing) {
  const SharedModel arm = ArmModel();
  ASSERT_TRUE(arm);
  Ur5eIk ik(arm);
  double pos[3], quat[4], q[6];
  ik.Fk(kArmHome.data(), pos, quat);
  pos[0] += 0.05;
  testing::ScopedAllocCounter counter;
  ik.Solve(pos, quat, kArmHome.data(), q);
  EXPECT_EQ(counter.count(), 0);
}

TEST(ArmControllerTest, TransformPinchToAttachmentIsTheMeasuredOne) {
  const SharedModel model = CubeSingleModel();
  ASSERT_TRUE(model);
  ArmController c(model.get(), ArmModel());
  // OGBench's model in 2.2.2: translation (0, 0, -0.1558), quaternion (0.7071, 0, 0, 0.7071).
  EXPECT_NEAR(c.pa_pos()[0], 0, 1e-9);
  EXPECT_NEAR(c.pa_pos()[1], 0, 1e-9);
  EXPECT_NEAR(c.pa_pos()[2], -0.1558, 1e-9);
  const double sign = c.pa_quat()[0] < 0 ? -1 : 1;
  EXPECT_NEAR(sign * c.pa_quat()[0], M_SQRT1_2, 1e-6);
  EXPECT_NEAR(sign * c.pa_quat()[3], M_SQRT1_2, 1e-6);
}

TEST(ArmControllerTest, WrapAngleIsIntoMinusPiPi) {
  EXPECT_NEAR(WrapAngle(M_PI + 0.1), -M_PI + 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI - 0.1), M_PI - 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(0.3), 0.3, 1e-12);
}

}  // namespace
}  // namespace dfc::actor
