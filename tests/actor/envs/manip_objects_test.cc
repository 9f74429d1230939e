// The scene's and puzzle's articulated objects (actor/envs/manip_objects_mjcf.h) and their
// mechanics (button_mechanics.h, scene_locks.h) in a world without the robot: a floor, the
// objects and a mocap probe that pushes a button the way a fingertip would. Checks MuJoCo's own
// masses, joint parameters and site positions of our model against OGBench's numbers
// (docs/tasks.md, "The manipulation objects"), the press detection on real contact dynamics, the
// lights-out toggle, and the locks: a locked drawer / window holds under a 2 s pull, an unlocked
// one opens, and button 1 is the window's lock.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "actor/envs/button_mechanics.h"
#include "actor/envs/manip_objects_mjcf.h"
#include "actor/envs/mujoco_model.h"
#include "actor/envs/scene_locks.h"
#include "tests/support/alloc_counter.h"

namespace dfc::actor {
namespace {

constexpr int kSubsteps = 25;  // one env step: 25 x 0.002 s

// A floor, the objects and a mocap probe (a 2 cm cube, parked high), with the manipulation
// models' options: timestep 0.002, implicit integrator (MuJoCo 2.2.2 has no implicitfast),
// elliptic cones, impratio 10.
std::string World(const std::string& objects) {
  return "<mujoco model=\"objects\">\n"
         "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
         "  <option timestep=\"0.002\" integrator=\"implicit\" cone=\"elliptic\" "
         "impratio=\"10\"/>\n"
         "  <worldbody>\n"
         "    <geom name=\"floor\" type=\"plane\" size=\"1 1 0.01\"/>\n" +
         objects +
         "    <body name=\"probe\" mocap=\"true\" pos=\"0 0 0.5\">\n"
         "      <geom type=\"box\" size=\"0.01 0.01 0.01\"/>\n"
         "    </body>\n"
         "  </worldbody>\n"
         "</mujoco>\n";
}

SharedModel MustCompile(const std::string& objects, const std::string& name) {
  auto model = CompileMjcf(World(objects), name);
  EXPECT_TRUE(model.ok()) << model.status().message();
  return model.ok() ? *model : nullptr;
}

int Id(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  EXPECT_GE(id, 0) << name;
  return id;
}

// The top of button i's cap (its uppermost cylinder: centre 0.0732 above the housing's centre
// at z 0.048, half-height 0.0044), where the probe's bottom face meets it.
constexpr double kCapTopZ = 0.048 + 0.0732 + 0.0044;

// Drives one world: env steps of 25 substeps with the probe moved linearly to (x, y, bottom z)
// over the step, and the press rule applied after each step as the envs do.
class ButtonWorld {
 public:
  ButtonWorld(SharedModel model, ButtonRule rule, int first_button_qpos)
      : model_(std::move(model)),
        data_(MakeData(model_.get())),
        rule_(rule),
        qpos0_(first_button_qpos),
        states_(rule.buttons, 0) {
    mj_forward(model_.get(), data_.get());
  }

  // One env step; returns the presses it registered.
  int Step(double x, double y, double bottom_z) {
    std::vector<double> prev(rule_.buttons), now(rule_.buttons);
    for (int i = 0; i < rule_.buttons; ++i) prev[i] = data_->qpos[qpos0_ + i];
    const std::array<double, 3> from = {data_->mocap_pos[0], data_->mocap_pos[1],
                                        data_->mocap_pos[2]};
    const std::array<double, 3> to = {x, y, bottom_z + 0.01};
    for (int k = 1; k <= kSubsteps; ++k) {
      const double f = static_cast<double>(k) / kSubsteps;
      for (int a = 0; a < 3; ++a) data_->mocap_pos[a] = from[a] + f * (to[a] - from[a]);
      mj_step(model_.get(), data_.get());
    }
    for (int i = 0; i < rule_.buttons; ++i) now[i] = data_->qpos[qpos0_ + i];
    return ApplyButtonPresses(rule_, prev.data(), now.data(), states_.data());
  }
  // Parks the probe above button (x, y), then holds it there for `steps`.
  int Hover(double x, double y, int steps) {
    int presses = 0;
    for (int s = 0; s < steps; ++s) presses += Step(x, y, kCapTopZ + 0.03);
    return presses;
  }
  // Lowers the probe onto (x, y) in 1 cm steps until its bottom is `depth` below the cap's top,
  // holds `hold` steps, and lifts it again; returns the presses registered on the way.
  int Push(double x, double y, double depth, int hold) {
    int presses = Hover(x, y, 2);
    for (double z = kCapTopZ + 0.02; z > kCapTopZ - depth; z -= 0.01) presses += Step(x, y, z);
    for (int s = 0; s < hold; ++s) presses += Step(x, y, kCapTopZ - depth);
    deepest_ = data_->qpos[qpos0_ + pushed_index(x, y)];
    return presses + Hover(x, y, 10);
  }

  int pushed_index(double x, double y) const {
    // The button nearest (x, y) among the joints' bodies.
    int best = 0;
    double best_d = 1e9;
    for (int i = 0; i < rule_.buttons; ++i) {
      const int body = model_->jnt_bodyid[mj_name2id(
          model_.get(), mjOBJ_JOINT,
          (std::string(kButtonJointPrefix) + std::to_string(i)).c_str())];
      const double dx = data_->xpos[3 * body] - x, dy = data_->xpos[3 * body + 1] - y;
      if (dx * dx + dy * dy < best_d) best_d = dx * dx + dy * dy, best = i;
    }
    return best;
  }

  mjData* data() { return data_.get(); }
  const mjModel* model() const { return model_.get(); }
  std::vector<std::int64_t>& states() { return states_; }
  double deepest() const { return deepest_; }
  double q(int i) const { return data_->qpos[qpos0_ + i]; }

 private:
  SharedModel model_;
  DataPtr data_;
  ButtonRule rule_;
  int qpos0_;
  std::vector<std::int64_t> states_;
  double deepest_ = 0;
};

// --- the model ---

TEST(ManipObjectsModelTest, SceneObjectsHaveOgbenchsJointsMassesAndSites) {
  const SharedModel model = MustCompile(SceneObjectsMjcf(), "scene-objects");
  ASSERT_NE(model, nullptr);
  const mjModel* m = model.get();
  // qpos order: button 0, button 1, drawer, window (after the robot and the cube in the full
  // model: 21, 22, 23, 24).
  ASSERT_EQ(m->nq, 4);
  ASSERT_EQ(m->nv, 4);
  EXPECT_EQ(m->jnt_qposadr[Id(m, mjOBJ_JOINT, "buttonbox_joint_0")], 0);
  EXPECT_EQ(m->jnt_qposadr[Id(m, mjOBJ_JOINT, "buttonbox_joint_1")], 1);
  EXPECT_EQ(m->jnt_qposadr[Id(m, mjOBJ_JOINT, kDrawerJoint)], 2);
  EXPECT_EQ(m->jnt_qposadr[Id(m, mjOBJ_JOINT, kWindowJoint)], 3);

  // Masses MuJoCo 2.2.2 gives OGBench's own files (visual meshes included).
  EXPECT_NEAR(m->body_mass[Id(m, mjOBJ_BODY, kDrawerBody)], 4.124, 5e-4);
  EXPECT_NEAR(m->body_mass[Id(m, mjOBJ_BODY, kWindowBody)], 2.022, 5e-4);
  for (const char* b : {"button_0", "button_1"}) {
    const int id = Id(m, mjOBJ_BODY, b);
    EXPECT_DOUBLE_EQ(m->body_mass[id], 0.01);
    EXPECT_DOUBLE_EQ(m->body_inertia[3 * id], 0.001);
    EXPECT_DOUBLE_EQ(m->body_ipos[3 * id + 1], -0.0774);
  }

  for (int i = 0; i < 2; ++i) {
    const int j = Id(m, mjOBJ_JOINT, "buttonbox_joint_" + std::to_string(i));
    const int dof = m->jnt_dofadr[j];
    EXPECT_EQ(m->jnt_type[j], mjJNT_SLIDE);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], -0.024);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], 0);
    EXPECT_DOUBLE_EQ(m->jnt_stiffness[j], 0.5);
    EXPECT_DOUBLE_EQ(m->qpos_spring[m->jnt_qposadr[j]], 0.5);
    EXPECT_DOUBLE_EQ(m->dof_damping[dof], 1);
    EXPECT_DOUBLE_EQ(m->dof_armature[dof], 0.001);
    EXPECT_DOUBLE_EQ(m->dof_frictionloss[dof], 0);
  }
  for (const char* name : {kDrawerJoint, kWindowJoint}) {
    const int j = Id(m, mjOBJ_JOINT, name);
    const int dof = m->jnt_dofadr[j];
    EXPECT_DOUBLE_EQ(m->dof_damping[dof], 2) << name;
    EXPECT_DOUBLE_EQ(m->dof_frictionloss[dof], 2) << name;
    EXPECT_DOUBLE_EQ(m->dof_armature[dof], 0.001) << name;
    EXPECT_EQ(m->jnt_limited[j], 1) << name;
  }
  const int drawer = Id(m, mjOBJ_JOINT, kDrawerJoint), window = Id(m, mjOBJ_JOINT, kWindowJoint);
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * drawer], -0.16);
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * drawer + 1], 0);
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * window], 0);
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * window + 1], 0.2);

  // Site positions at rest (MuJoCo 2.2.2 on OGBench's files: the same to 1e-6). btntop_1 sits
  // 4.2 mm lower than btntop_0, as upstream's.
  DataPtr d = MakeData(m);
  mj_forward(m, d.get());
  auto site = [&](const char* name) {
    const int s = Id(m, mjOBJ_SITE, name);
    return std::array<double, 3>{d->site_xpos[3 * s], d->site_xpos[3 * s + 1],
                                 d->site_xpos[3 * s + 2]};
  };
  const auto expect_at = [&](const char* name, std::array<double, 3> want) {
    const auto got = site(name);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], want[a], 1e-6) << name << " axis " << a;
  };
  expect_at("btntop_0", {0.58, -0.050062, 0.1254});
  expect_at("btntop_1", {0.58, 0.049942, 0.1212});
  expect_at(kDrawerHandleSite, {0.330287, -0.24, 0.08});
  expect_at(kDrawerTargetSite, {0.330287, -0.24, 0.0801});
  expect_at(kWindowHandleSite, {0.286, 0.225, 0.237});
  expect_at(kWindowTargetSite, {0.286, 0.225, 0.2371});

  // Opening the drawer (q -> -0.16) moves its handle towards +y; opening the window (q -> 0.2)
  // moves its handle towards +x.
  d->qpos[2] = kDrawerOpenQ;
  d->qpos[3] = kWindowOpenQ;
  mj_forward(m, d.get());
  EXPECT_NEAR(site(kDrawerHandleSite)[1], -0.08, 1e-3);
  EXPECT_NEAR(site(kWindowHandleSite)[0], 0.486, 1e-6);
}

TEST(ManipObjectsModelTest, PuzzleButtonsStandOnOgbenchsGrid) {
  for (int n : {3, 4}) {
    const SharedModel model = MustCompile(PuzzleButtonsMjcf(n, n), "puzzle-objects");
    ASSERT_NE(model, nullptr);
    const mjModel* m = model.get();
    ASSERT_EQ(m->nq, n * n);
    DataPtr d = MakeData(m);
    mj_forward(m, d.get());
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        const int i = r * n + c;
        EXPECT_EQ(m->jnt_qposadr[Id(m, mjOBJ_JOINT, "buttonbox_joint_" + std::to_string(i))], i);
        const int s = Id(m, mjOBJ_SITE, "btntop_" + std::to_string(i));
        // 3 x 3: x in {.325, .425, .525}, y in {-.1, 0, .1}; 4 x 4: x .275 .. .575, y -.15 .. .15.
        EXPECT_NEAR(d->site_xpos[3 * s], 0.425 - 0.05 * (n - 1) + 0.1 * r, 1e-9);
        EXPECT_NEAR(d->site_xpos[3 * s + 1], -0.05 * (n - 1) + 0.1 * c - 0.0000616, 1e-6);
        EXPECT_NEAR(d->site_xpos[3 * s + 2], 0.1254, 1e-6);  // every puzzle top as btntop_0
      }
    }
  }
}

// --- press detection ---

TEST(ButtonMechanicsTest, APressIsTheStepThatCrossesMinus002Downwards) {
  EXPECT_TRUE(ButtonPressed(-0.019, -0.02));     // reaching -0.02 counts
  EXPECT_TRUE(ButtonPressed(0, -0.024));         // one fast step through it
  EXPECT_TRUE(ButtonPressed(-0.0199, -0.0201));  // barely across
  EXPECT_FALSE(ButtonPressed(0, -0.019));        // a shallow push
  EXPECT_FALSE(ButtonPressed(-0.02, -0.024));    // already down: no second press while held
  EXPECT_FALSE(ButtonPressed(-0.021, -0.024));
  EXPECT_FALSE(ButtonPressed(-0.024, 0));  // the release
  EXPECT_FALSE(ButtonPressed(-0.015, -0.01));
}

TEST(ButtonMechanicsTest, SceneRuleTogglesOnlyThePressedButton) {
  const ButtonRule scene{2, 0, 0};
  std::vector<std::int64_t> s = {0, 1};
  const double up[2] = {0, 0}, down0[2] = {-0.024, 0}, down1[2] = {0, -0.024};
  EXPECT_EQ(ApplyButtonPresses(scene, up, down0, s.data()), 1);
  EXPECT_EQ(s, (std::vector<std::int64_t>{1, 1}));
  EXPECT_EQ(ApplyButtonPresses(scene, up, down1, s.data()), 1);
  EXPECT_EQ(s, (std::vector<std::int64_t>{1, 0}));
  EXPECT_EQ(ApplyButtonPresses(scene, down1, down1, s.data()), 0);  // held: nothing
  EXPECT_EQ(s, (std::vector<std::int64_t>{1, 0}));
}

TEST(ButtonMechanicsTest, PuzzleRuleTogglesThePressedButtonAndItsNeighbours) {
  const ButtonRule grid{9, 3, 3};
  std::vector<double> up(9, 0);
  for (const auto& [button, lit] : std::vector<std::pair<int, int>>{{4, 5}, {1, 4}, {0, 3}}) {
    std::vector<double> down = up;
    down[button] = -0.024;
    std::vector<std::int64_t> s(9, 0);
    EXPECT_EQ(ApplyButtonPresses(grid, up.data(), down.data(), s.data()), 1);
    int on = 0;
    for (auto v : s) on += static_cast<int>(v);
    EXPECT_EQ(on, lit) << "button " << button;
    EXPECT_EQ(s[button], 1);
  }
}

// A fingertip-like probe on the real contact dynamics: the spring holds a button up, a shallow
// push registers nothing, a full push registers exactly once however long it is held, and the
// spring brings the button back so the next push registers again.
TEST(ButtonMechanicsTest, ProbePushesOnThePuzzleToggleTheRightButtons) {
  const int n = 3;
  ButtonWorld w(MustCompile(PuzzleButtonsMjcf(n, n), "puzzle-3x3-objects"), ButtonRule{9, 3, 3}, 0);
  const auto x = [&](int r) { return PuzzleButtonX(n, r); };
  const auto y = [&](int c) { return PuzzleButtonY(n, c); };
  auto lit = [&] {
    int on = 0;
    for (auto v : w.states()) on += static_cast<int>(v);
    return on;
  };

  // At rest for 1 s: every button stays up against its 0 limit (the spring's 0.25 N beats the
  // 0.1 N weight), nothing registers.
  EXPECT_EQ(w.Hover(x(1), y(1), 20), 0);
  for (int i = 0; i < 9; ++i) EXPECT_GT(w.q(i), -1e-3) << i;

  // A shallow push (probe 1.6 cm into the cap's 2.4 cm travel) stays above -0.02: no press.
  EXPECT_EQ(w.Push(x(1), y(1), 0.016, 10), 0);
  EXPECT_LT(w.deepest(), -0.013) << "the push should go most of the way to -0.02";
  EXPECT_GT(w.deepest(), -0.02);
  EXPECT_EQ(lit(), 0);

  // A full push of the centre, held 0.5 s: one press, 5 buttons lit.
  EXPECT_EQ(w.Push(x(1), y(1), 0.03, 10), 1);
  EXPECT_LT(w.deepest(), -0.02);
  EXPECT_EQ(lit(), 5);
  EXPECT_GT(w.q(4), -0.02);  // released: back up
  // The same button again: it toggles back.
  EXPECT_EQ(w.Push(x(1), y(1), 0.03, 3), 1);
  EXPECT_EQ(lit(), 0);
  // An edge (0, 1) toggles 4, a corner (2, 2) toggles 3.
  EXPECT_EQ(w.Push(x(0), y(1), 0.03, 3), 1);
  EXPECT_EQ(lit(), 4);
  EXPECT_EQ(w.states(), (std::vector<std::int64_t>{1, 1, 1, 0, 1, 0, 0, 0, 0}));
  EXPECT_EQ(w.Push(x(2), y(2), 0.03, 3), 1);
  EXPECT_EQ(w.states(), (std::vector<std::int64_t>{1, 1, 1, 0, 1, 1, 0, 1, 1}));
}

// --- the scene's locks ---

// Pulls the drawer open (world +y) and the window open (world +x) with `force` N on each for
// `seconds`; returns how far each moved.
std::array<double, 2> Pull(const mjModel* m, mjData* d, double force, double seconds) {
  const int drawer = mj_name2id(m, mjOBJ_BODY, kDrawerBody);
  const int window = mj_name2id(m, mjOBJ_BODY, kWindowBody);
  const double q0[2] = {d->qpos[2], d->qpos[3]};
  const int steps = static_cast<int>(std::lround(seconds / m->opt.timestep));
  for (int k = 0; k < steps; ++k) {
    mju_zero(d->xfrc_applied, 6 * m->nbody);
    d->xfrc_applied[6 * drawer + 1] = force;
    d->xfrc_applied[6 * window + 0] = force;
    mj_step(m, d);
  }
  mju_zero(d->xfrc_applied, 6 * m->nbody);
  return {std::abs(d->qpos[2] - q0[0]), std::abs(d->qpos[3] - q0[1])};
}

TEST(SceneLocksTest, ALockedSlideHoldsUnderA2sPullAndAnUnlockedOneOpens) {
  const SharedModel shared = MustCompile(SceneObjectsMjcf(), "scene-objects");
  ASSERT_NE(shared, nullptr);
  PrivateModel own = CopyModel(shared.get());
  auto locks = SceneLocks::Find(own.get());
  ASSERT_TRUE(locks.ok()) << locks.status().message();
  DataPtr d = MakeData(own.get());

  // Both locked (buttons 0, 0): 50 N for 2 s moves neither by 1 mm (1e6 damping: ~0.1 mm).
  std::int64_t states[2] = {0, 0};
  locks->Apply(states, own.get());
  EXPECT_EQ(own->dof_damping[locks->drawer_dof()], 1e6);
  EXPECT_EQ(own->dof_damping[locks->window_dof()], 1e6);
  mj_forward(own.get(), d.get());
  auto moved = Pull(own.get(), d.get(), 50, 2.0);
  EXPECT_LT(moved[0], 1e-3);
  EXPECT_LT(moved[1], 1e-3);

  // Button 0 on: the drawer opens fully, the window (button 1 still 0) holds.
  states[0] = 1;
  locks->Apply(states, own.get());
  moved = Pull(own.get(), d.get(), 50, 2.0);
  EXPECT_NEAR(d->qpos[2], kDrawerOpenQ, 2e-3);
  EXPECT_LT(moved[1], 1e-3);

  // Button 1 on, button 0 off: now the window opens and the drawer (open) cannot be pushed shut.
  states[0] = 0;
  states[1] = 1;
  locks->Apply(states, own.get());
  const double drawer_before = d->qpos[2];
  moved = Pull(own.get(), d.get(), 50, 2.0);
  EXPECT_NEAR(d->qpos[3], kWindowOpenQ, 2e-3);
  mju_zero(d->xfrc_applied, 6 * own->nbody);
  d->xfrc_applied[6 * mj_name2id(own.get(), mjOBJ_BODY, kDrawerBody) + 1] = -50;
  for (int k = 0; k < 1000; ++k) mj_step(own.get(), d.get());
  EXPECT_LT(std::abs(d->qpos[2] - drawer_before), 1e-3);

  // The shared model is untouched: only the private copy's damping changed.
  EXPECT_EQ(shared->dof_damping[locks->drawer_dof()], 2);
  EXPECT_EQ(shared->dof_damping[locks->window_dof()], 2);
}

TEST(SceneLocksTest, PressingButton1TogglesTheWindowLock) {
  const SharedModel shared = MustCompile(SceneObjectsMjcf(), "scene-objects");
  ASSERT_NE(shared, nullptr);
  // The probe world steps the shared model; the lock state it computes is applied to a private
  // copy that is then pulled.
  ButtonWorld w(shared, ButtonRule{2, 0, 0}, 0);
  EXPECT_EQ(w.Push(0.58, 0.05, 0.03, 5), 1);  // button 1 (y +0.05)
  EXPECT_EQ(w.states(), (std::vector<std::int64_t>{0, 1}));

  PrivateModel own = CopyModel(shared.get());
  auto locks = SceneLocks::Find(own.get());
  ASSERT_TRUE(locks.ok());
  locks->Apply(w.states().data(), own.get());
  DataPtr d = MakeData(own.get());
  mj_forward(own.get(), d.get());
  auto moved = Pull(own.get(), d.get(), 50, 2.0);
  EXPECT_GT(moved[1], 0.15);  // the window opened
  EXPECT_LT(moved[0], 1e-3);  // the drawer stayed locked

  // Pressing button 1 again locks the window.
  EXPECT_EQ(w.Push(0.58, 0.05, 0.03, 5), 1);
  EXPECT_EQ(w.states(), (std::vector<std::int64_t>{0, 0}));
  locks->Apply(w.states().data(), own.get());
  d->qpos[3] = 0;
  mj_forward(own.get(), d.get());
  moved = Pull(own.get(), d.get(), 50, 2.0);
  EXPECT_LT(moved[1], 1e-3);
}

TEST(SceneLocksTest, FindNamesAMissingJoint) {
  const SharedModel puzzle = MustCompile(PuzzleButtonsMjcf(3, 3), "puzzle-objects");
  ASSERT_NE(puzzle, nullptr);
  auto locks = SceneLocks::Find(puzzle.get());
  ASSERT_FALSE(locks.ok());
  EXPECT_NE(locks.status().message().find("drawer_slide"), std::string::npos);
}

TEST(ButtonMechanicsTest, PressesAndLocksAllocateNothing) {
  const SharedModel shared = MustCompile(SceneObjectsMjcf(), "scene-objects");
  ASSERT_NE(shared, nullptr);
  PrivateModel own = CopyModel(shared.get());
  auto locks = SceneLocks::Find(own.get());
  ASSERT_TRUE(locks.ok());
  const ButtonRule grid{16, 4, 4};
  double up[16] = {}, down[16] = {};
  for (double& q : down) q = -0.024;
  std::int64_t s[16] = {};
  dfc::testing::ScopedAllocCounter counter;
  EXPECT_EQ(ApplyButtonPresses(grid, up, down, s), 16);
  locks->Apply(s, own.get());
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace dfc::actor
