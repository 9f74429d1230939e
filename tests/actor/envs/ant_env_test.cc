// The ant and its maze tasks (actor/envs/ant_mjcf.h, ant_maze_env.h) against the published
// numbers (docs/tasks.md, "The ant"): MuJoCo's own masses and inertias of our model, free fall,
// which joint each motor drives; D4RL's and OGBench's reset noise, goal jitter, success radius
// and reward timing, episode limits and no fall termination; a scripted gait that walks; and
// Reset / Step without allocation.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "actor/envs/ant_maze_env.h"
#include "actor/envs/ant_mjcf.h"
#include "actor/envs/ant_xy_env.h"
#include "actor/envs/registry.h"
#include "common/rng.h"
#include "common/tasks/task_registry.h"
#include "tests/support/alloc_counter.h"

namespace dfc::actor {
namespace {

SharedModel OpenFloorAnt() {
  auto model = CompileMjcf(AntMjcf(nullptr), "ant");
  EXPECT_TRUE(model.ok()) << model.status().message();
  return *model;
}

std::unique_ptr<AntMazeEnv> MustEnv(const std::string& name) {
  auto env = MakeAntMazeEnv(name);
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::move(env).value();
}

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double Std(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(AntModelTest, MassesInertiasAndLayoutMatchThePublishedAnt) {
  const SharedModel model = OpenFloorAnt();
  const mjModel* m = model.get();
  EXPECT_EQ(m->nq, 15);
  EXPECT_EQ(m->nv, 14);
  EXPECT_EQ(m->nu, 8);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.02);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  double total = 0;
  for (int b = 0; b < m->nbody; ++b) total += m->body_mass[b];
  EXPECT_NEAR(total, 0.910880, 1e-6);
  auto body = [&](const char* name) { return mj_name2id(m, mjOBJ_BODY, name); };
  EXPECT_NEAR(m->body_mass[body("torso")], 0.327249, 1e-6);
  for (int n = 1; n <= 4; ++n) {
    const std::string k = std::to_string(n);
    for (const std::string& part : {"leg_" + k, "thigh_" + k}) {
      const int b = body(part.c_str());
      ASSERT_GE(b, 0) << part;
      EXPECT_NEAR(m->body_mass[b], 0.039158, 1e-6) << part;
      EXPECT_NEAR(m->body_inertia[3 * b + 0], 0.000567966, 1e-9) << part;
      EXPECT_NEAR(m->body_inertia[3 * b + 1], 0.000567966, 1e-9) << part;
      EXPECT_NEAR(m->body_inertia[3 * b + 2], 0.000118442, 1e-9) << part;
    }
    const int shin = body(("shin_" + k).c_str());
    EXPECT_NEAR(m->body_mass[shin], 0.067592, 1e-6);
    EXPECT_NEAR(m->body_inertia[3 * shin + 0], 0.00267479, 1e-8);
    EXPECT_NEAR(m->body_inertia[3 * shin + 2], 0.000209432, 1e-9);
  }
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(m->body_inertia[3 * body("torso") + axis], 0.00818123, 1e-8);
  }
  // Motors in the datasets' order, each on its joint, torque 30 per unit of ctrl in [-1, 1].
  const char* order[8] = {"hip_4", "ankle_4", "hip_1", "ankle_1",
                          "hip_2", "ankle_2", "hip_3", "ankle_3"};
  for (int u = 0; u < 8; ++u) {
    EXPECT_STREQ(mj_id2name(m, mjOBJ_ACTUATOR, u), order[u]);
    const int joint = m->actuator_trnid[2 * u];
    EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, joint), order[u]);
    EXPECT_EQ(m->jnt_qposadr[joint], 7 + kAntMotorJoint[u]) << order[u];
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * u], 30.0);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * u + 1], 1.0);
  }
  // Joint ranges (degrees in the MJCF, radians in the model) and defaults.
  const double deg = M_PI / 180;
  const double ankle_lo[4] = {30, -70, -70, 30};
  for (int n = 1; n <= 4; ++n) {
    const int hip = mj_name2id(m, mjOBJ_JOINT, ("hip_" + std::to_string(n)).c_str());
    const int ankle = mj_name2id(m, mjOBJ_JOINT, ("ankle_" + std::to_string(n)).c_str());
    EXPECT_NEAR(m->jnt_range[2 * hip], -30 * deg, 1e-12);
    EXPECT_NEAR(m->jnt_range[2 * ankle], ankle_lo[n - 1] * deg, 1e-12);
    EXPECT_DOUBLE_EQ(m->dof_armature[m->jnt_dofadr[hip]], 1.0);
    EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[ankle]], 1.0);
  }
}

// Ankles in the middle of their ranges (at qpos0 they are outside them and the limits push).
void AnklesMidRange(mjData* d) {
  const double deg = M_PI / 180;
  d->qpos[8] = 50 * deg;
  d->qpos[10] = -50 * deg;
  d->qpos[12] = -50 * deg;
  d->qpos[14] = 50 * deg;
}

// High above the floor, with no joint pushed by a limit or a motor, nothing but gravity acts: the
// centre of mass falls as z0 - g t^2 / 2 and keeps its xy (RK4 integrates that exactly). (With
// the ankles at qpos0 the limits move the legs, and the joints' armature, a rotor inertia with
// no mass behind it, then takes 0.3 mm off the fall in a second: not a free body any more.)
TEST(AntModelTest, FreeFallOfTheCentreOfMassMatchesGravity) {
  const SharedModel model = OpenFloorAnt();
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  d->qpos[2] = 20;
  AnklesMidRange(d.get());
  mj_forward(m, d.get());
  const int torso = mj_name2id(m, mjOBJ_BODY, "torso");
  const double x0 = d->subtree_com[3 * torso], z0 = d->subtree_com[3 * torso + 2];
  const int steps = 50;  // 1 s
  for (int s = 0; s < steps; ++s) mj_step(m, d.get());
  mj_forward(m, d.get());
  const double t = steps * m->opt.timestep;
  const double g = -m->opt.gravity[2];
  EXPECT_NEAR(g, 9.81, 1e-12);
  EXPECT_NEAR(d->subtree_com[3 * torso + 2], z0 - 0.5 * g * t * t, 1e-6);
  EXPECT_NEAR(d->subtree_com[3 * torso], x0, 1e-9);
}

// Motor k, pushed alone for one action from rest in the air, moves the joint the datasets say it
// drives, in the positive direction, more than any other joint moves (relative to no push).
TEST(AntModelTest, CommandingMotorKMovesJointK) {
  const SharedModel model = OpenFloorAnt();
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  auto rest = [&] {
    mj_resetData(m, d.get());
    d->qpos[2] = 5;
    AnklesMidRange(d.get());  // so no limit pushes them
    mj_forward(m, d.get());
  };
  auto angles_after = [&](int motor) {
    rest();
    for (int u = 0; u < 8; ++u) d->ctrl[u] = u == motor ? 1.0 : 0.0;
    for (int s = 0; s < kAntFrameSkip; ++s) mj_step(m, d.get());
    return std::vector<double>(d->qpos + 7, d->qpos + 15);
  };
  const std::vector<double> idle = angles_after(-1);
  for (int u = 0; u < 8; ++u) {
    const std::vector<double> pushed = angles_after(u);
    int moved = -1;
    double most = 0;
    for (int j = 0; j < 8; ++j) {
      const double delta = std::abs(pushed[j] - idle[j]);
      if (delta > most) most = delta, moved = j;
    }
    EXPECT_EQ(moved, kAntMotorJoint[u]) << "motor " << mj_id2name(m, mjOBJ_ACTUATOR, u);
    EXPECT_GT(pushed[kAntMotorJoint[u]] - idle[kAntMotorJoint[u]], 0.01)
        << "motor " << mj_id2name(m, mjOBJ_ACTUATOR, u);
  }
}

TEST(AntMazeEnvTest, NamesMapToTheFamiliesAndTheRegistrysFacts) {
  for (const char* name :
       {"antmaze-umaze-v2", "antmaze-umaze-diverse-v2", "antmaze-medium-play-v2",
        "antmaze-medium-diverse-v2", "antmaze-large-play-v2", "antmaze-large-diverse-v2",
        "antmaze-medium-navigate-v0", "antmaze-large-navigate-singletask-task3-v0",
        "antmaze-giant-stitch-singletask-task5-v0"}) {
    SCOPED_TRACE(name);
    auto env = MakeEnv(name);
    ASSERT_TRUE(env.ok()) << env.status().message();
    auto info = tasks::FindTask(name);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ((*env)->spec().obs_dim, 29);
    EXPECT_EQ((*env)->spec().action_dim, 8);
    EXPECT_EQ((*env)->spec().obs_dim, info->obs_dim);
    EXPECT_EQ((*env)->spec().qpos_dim, info->qpos_dim);
    EXPECT_EQ((*env)->spec().qvel_dim, info->qvel_dim);
    EXPECT_EQ((*env)->spec().max_episode_steps, info->max_episode_steps);
  }
  EXPECT_EQ(MustEnv("antmaze-umaze-v2")->spec().max_episode_steps, 700);
  EXPECT_EQ(MustEnv("antmaze-large-play-v2")->spec().max_episode_steps, 1000);
  EXPECT_EQ(MustEnv("antmaze-large-play-v2")->ant_maze().family, AntFamily::kD4rl);
  EXPECT_EQ(MustEnv("antmaze-large-navigate-v0")->ant_maze().family, AntFamily::kOgbench);
  // OGBench's singletask goal is a cell centre; a task the registry's relabelling agrees with.
  auto large3 = MustEnv("antmaze-large-navigate-singletask-task3-v0");
  const auto rule = *tasks::FindTask("antmaze-large-navigate-singletask-task3-v0")->success;
  EXPECT_EQ(large3->goal_xy()[0], rule.goal[0]);
  EXPECT_EQ(large3->goal_xy()[1], rule.goal[1]);
  EXPECT_EQ(rule.threshold, 0.5);
  for (const char* bad :
       {"antmaze-umaze-play-v2", "antmaze-teleport-navigate-v0", "antmaze-large-v2"}) {
    auto env = MakeEnv(bad);
    ASSERT_FALSE(env.ok()) << bad;
    EXPECT_NE(env.status().message().find("antmaze-large-play-v2"), std::string::npos)
        << env.status().message();
  }
}

TEST(AntMazeEnvTest, D4rlResetNoiseAndGoalJitterHaveThePublishedRanges) {
  auto env = MustEnv("antmaze-umaze-v2");
  const auto goal_cell = env->grid().Center({3, 1});
  std::vector<double> gx, gy, x, y, z, qvel;
  std::vector<float> obs(29);
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    env->Reset(seed, obs.data());
    gx.push_back(env->goal_xy()[0] - goal_cell[0]);
    gy.push_back(env->goal_xy()[1] - goal_cell[1]);
    x.push_back(obs[0]);
    y.push_back(obs[1]);
    z.push_back(obs[2]);
    for (int i = 15; i < 29; ++i) qvel.push_back(obs[i]);
  }
  // Goal: U(0, 1) + U(0, 0.5) per coordinate, drawn at every reset: in [0, 1.5], mean 0.75, std
  // sqrt(1/12 + 0.25/12) = 0.323 (tolerances: about 3.5 standard errors over 400 draws).
  for (const auto* g : {&gx, &gy}) {
    EXPECT_GE(*std::min_element(g->begin(), g->end()), 0.0);
    EXPECT_LE(*std::max_element(g->begin(), g->end()), 1.5);
    EXPECT_NEAR(Mean(*g), 0.75, 0.06);
    EXPECT_NEAR(Std(*g), 0.323, 0.04);
  }
  // Start: the origin plus U(-0.1, 0.1) per qpos coordinate (std 0.0577), qvel N(0, 0.1^2).
  for (const auto* c : {&x, &y}) {
    EXPECT_LE(*std::max_element(c->begin(), c->end()), 0.1);
    EXPECT_GE(*std::min_element(c->begin(), c->end()), -0.1);
    EXPECT_NEAR(Mean(*c), 0.0, 0.01);
    EXPECT_NEAR(Std(*c), 0.0577, 0.008);
  }
  EXPECT_NEAR(Mean(z), 0.75, 0.01);
  EXPECT_NEAR(Mean(qvel), 0.0, 0.005);
  EXPECT_NEAR(Std(qvel), 0.1, 0.005);
}

TEST(AntMazeEnvTest, OgbenchResetPlacesTheAntAtTheInitCellWithUniformNoise) {
  auto env = MustEnv("antmaze-large-navigate-singletask-task2-v0");  // init (5,4) -> goal (7,1)
  const auto init = env->grid().Center({5, 4});
  std::vector<double> x, y, z, qvel;
  std::vector<float> obs(29);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    env->Reset(seed, obs.data());
    x.push_back(obs[0] - init[0]);
    y.push_back(obs[1] - init[1]);
    z.push_back(obs[2]);
    for (int i = 15; i < 29; ++i) qvel.push_back(obs[i]);
    EXPECT_EQ(env->goal_xy()[0], env->grid().Center({7, 1})[0]);
    EXPECT_EQ(env->goal_xy()[1], env->grid().Center({7, 1})[1]);
  }
  for (const auto* c : {&x, &y}) {
    EXPECT_LE(*std::max_element(c->begin(), c->end()), 1.0);
    EXPECT_GE(*std::min_element(c->begin(), c->end()), -1.0);
    EXPECT_NEAR(Mean(*c), 0.0, 0.15);
    EXPECT_NEAR(Std(*c), 0.577, 0.08);  // U(-1, 1)
  }
  // The episode starts from a fresh noisy reset (OGBench's random-action steps only make its goal
  // observation): standing height and the reset's velocity noise, not a state after 5 steps.
  EXPECT_NEAR(Mean(z), 0.75, 0.01);
  EXPECT_NEAR(Mean(qvel), 0.0, 0.005);
  EXPECT_NEAR(Std(qvel), 0.1, 0.005);
}

// The ant in the air, `from` the goal, flying at `vx` for one step (0.1 s) with no control.
StepResult Fly(AntMazeEnv& env, double from, double vx, std::uint64_t seed) {
  std::vector<float> obs(29), zero(8, 0.0f);
  env.Reset(seed, obs.data());
  mjData* d = env.data();
  d->qpos[0] = env.goal_xy()[0] + from;
  d->qpos[1] = env.goal_xy()[1];
  d->qpos[2] = 4;  // no contact during the step
  for (int i = 0; i < 14; ++i) d->qvel[i] = 0;
  d->qvel[0] = vx;
  mj_forward(env.model(), d);
  return env.Step(zero.data(), obs.data());
}

TEST(AntMazeEnvTest, SuccessRadiusAndRewardTimingPerFamily) {
  auto d4rl = MustEnv("antmaze-medium-play-v2");
  auto ogbench = MustEnv("antmaze-medium-navigate-v0");
  // Inside the radius before the step, outside after it (0.3 -> 0.7 past the goal).
  StepResult r = Fly(*d4rl, -0.3, 10, 1);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.reward, 0.0f);  // D4RL judges the state after the step
  EXPECT_FALSE(r.terminated);
  r = Fly(*ogbench, -0.3, 10, 1);
  EXPECT_TRUE(r.success);  // OGBench judges the state before it ('pre')
  EXPECT_EQ(r.reward, 0.0f);
  EXPECT_TRUE(r.terminated);
  // Outside before (0.9 away), inside after.
  r = Fly(*d4rl, -0.9, 9, 2);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.reward, 1.0f);
  EXPECT_TRUE(r.terminated);
  r = Fly(*ogbench, -0.9, 9, 2);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.reward, -1.0f);
  EXPECT_FALSE(r.terminated);
  // The radius is 0.5: 0.45 succeeds, 0.55 does not.
  for (AntMazeEnv* env : {d4rl.get(), ogbench.get()}) {
    // At rest 0.45 from the goal: inside the radius before and after the step, either timing.
    EXPECT_TRUE(Fly(*env, -0.45, 0, 3).success);
    std::vector<float> obs(29);
    env->Reset(3, obs.data());
    env->data()->qpos[0] = env->goal_xy()[0] + 0.45;
    env->data()->qpos[1] = env->goal_xy()[1];
    EXPECT_TRUE(env->AtGoal());
    env->data()->qpos[0] = env->goal_xy()[0] + 0.55;
    EXPECT_FALSE(env->AtGoal());
  }
}

TEST(AntMazeEnvTest, EpisodesTruncateAtTheLimitAndNeverTerminateOnAFall) {
  for (const auto& [name, limit] : std::vector<std::pair<std::string, int>>{
           {"antmaze-umaze-v2", 700}, {"antmaze-medium-navigate-v0", 1000}}) {
    SCOPED_TRACE(name);
    auto env = MustEnv(name);
    std::vector<float> obs(29), zero(8, 0.0f);
    env->Reset(5, obs.data());
    // Upside down on the floor: a fallen ant.
    mjData* d = env->data();
    d->qpos[2] = 0.3;
    d->qpos[3] = 0;
    d->qpos[4] = 1;
    mj_forward(env->model(), d);
    int steps = 0;
    StepResult r;
    do {
      r = env->Step(zero.data(), obs.data());
      ++steps;
    } while (!r.terminated && !r.truncated);
    EXPECT_EQ(steps, limit);
    EXPECT_TRUE(r.truncated);
    EXPECT_FALSE(r.terminated);
    EXPECT_LT(obs[2], 0.5) << "the ant was meant to lie fallen";
    EXPECT_EQ(env->simulator_warnings(), 0);
  }
}

TEST(AntMazeEnvTest, ANonFiniteActionIsRefusedAndTheStateKept) {
  auto env = MustEnv("antmaze-medium-navigate-v0");
  std::vector<float> obs(29), before(29), action(8, 0.0f);
  env->Reset(7, obs.data());
  before = obs;
  action[3] = std::nanf("");
  const StepResult r = env->Step(action.data(), obs.data());
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(env->simulator_warnings(), 1);
  EXPECT_EQ(obs, before);
}

// An open-loop trot (hips and ankles of diagonal pairs in phase, the pairs in antiphase) carries
// the ant away from where it started: the motors, their order and the contacts make a walker.
TEST(AntMazeEnvTest, AScriptedGaitMovesTheAnt) {
  auto env = MustEnv("antmaze-medium-navigate-v0");
  std::vector<float> obs(29), action(8);
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    env->Reset(seed, obs.data());
    const double x0 = obs[0], y0 = obs[1];
    // Joint order of the angles: hip_1, ankle_1, ..., ankle_4; motor u drives kAntMotorJoint[u].
    // Diagonal legs in phase, the pairs in antiphase, 1.25 Hz at 10 steps per second.
    for (int t = 0; t < 100; ++t) {
      const double phase = 2 * M_PI * t / 8.0;
      for (int u = 0; u < 8; ++u) {
        const int joint = kAntMotorJoint[u];
        const int leg = joint / 2;  // 0..3 for legs 1..4
        const bool hip = joint % 2 == 0;
        const double leg_phase = phase + ((leg == 0 || leg == 2) ? 0 : M_PI);
        action[u] = static_cast<float>(hip ? std::sin(leg_phase) : std::cos(leg_phase));
      }
      const StepResult r = env->Step(action.data(), obs.data());
      ASSERT_FALSE(r.truncated);
    }
    // 2.8 to 4.6 m in these 10 s over the four seeds; standing still it drifts by centimetres.
    EXPECT_GT(std::hypot(obs[0] - x0, obs[1] - y0), 1.5)
        << "seed " << seed << ": x " << obs[0] - x0 << " y " << obs[1] - y0;
    env->Reset(seed, obs.data());
    std::fill(action.begin(), action.end(), 0.0f);
    for (int t = 0; t < 100; ++t) env->Step(action.data(), obs.data());
    EXPECT_LT(std::hypot(obs[0] - x0, obs[1] - y0), 0.3) << "seed " << seed;
  }
}

TEST(AntMazeEnvTest, ResetAndStepAllocateNothing) {
  for (const char* name : {"antmaze-umaze-v2", "antmaze-large-navigate-v0"}) {
    auto env = MustEnv(name);
    std::vector<float> obs(29), action(8, 0.3f);
    env->Reset(1, obs.data());
    env->Step(action.data(), obs.data());
    testing::ScopedAllocCounter counter;
    for (int episode = 0; episode < 3; ++episode) {
      env->Reset(100 + episode, obs.data());
      for (int t = 0; t < 20; ++t) env->Step(action.data(), obs.data());
    }
    EXPECT_EQ(counter.count(), 0) << name;
  }
}

std::unique_ptr<Env> MustMake(const std::string& name) {
  auto env = MakeEnv(name);
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::move(env).value();
}

TEST(AntXyEnvTest, ObservesTheAntWithoutItsXyAndAUnitDirection) {
  auto made = MustMake("ant-xy-v0");
  auto& env = static_cast<AntXyEnv&>(*made);
  EXPECT_EQ(env.spec().obs_dim, 29);
  EXPECT_EQ(env.spec().action_dim, 8);
  EXPECT_EQ(env.spec().max_episode_steps, 1000);
  EXPECT_EQ(tasks::FindTask("ant-xy-v0")->obs_dim, 29);
  std::vector<float> obs(29), qpos(15), qvel(14);
  std::vector<double> cos2;
  double zx = 0, zy = 0;
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    env.Reset(seed, obs.data());
    env.GetQpos(qpos.data());
    env.GetQvel(qvel.data());
    for (int i = 0; i < 13; ++i) ASSERT_EQ(obs[i], qpos[2 + i]);
    for (int i = 0; i < 14; ++i) ASSERT_EQ(obs[13 + i], qvel[i]);
    EXPECT_NEAR(std::hypot(obs[27], obs[28]), 1.0, 1e-6);
    EXPECT_FLOAT_EQ(obs[27], static_cast<float>(env.direction()[0]));
    zx += obs[27];
    zy += obs[28];
    cos2.push_back(std::cos(2 * std::atan2(obs[28], obs[27])));
  }
  // Uniform on the circle: E[z] = 0, E[cos 2 theta] = 0 (standard errors ~0.035 over 400).
  EXPECT_NEAR(zx / 400, 0.0, 0.12);
  EXPECT_NEAR(zy / 400, 0.0, 0.12);
  EXPECT_NEAR(Mean(cos2), 0.0, 0.12);
}

TEST(AntXyEnvTest, RewardIsTheDisplacementAlongTheDirectionWhichChangesEvery100Steps) {
  auto made = MustMake("ant-xy-v0");
  auto& env = static_cast<AntXyEnv&>(*made);
  std::vector<float> obs(29), action(8, 0.0f);
  env.Reset(3, obs.data());
  env.set_direction(0.6, 0.8);
  Rng rng(9);
  std::array<double, 2> z = env.direction();
  for (int t = 1; t <= 250; ++t) {
    for (float& a : action) a = static_cast<float>(rng.Uniform(-1, 1));
    const auto before = env.xy();
    const StepResult r = env.Step(action.data(), obs.data());
    if (r.terminated) break;
    const auto after = env.xy();
    ASSERT_NEAR(r.reward, (after[0] - before[0]) * z[0] + (after[1] - before[1]) * z[1], 1e-6)
        << "step " << t;
    EXPECT_FALSE(r.success);
    const std::array<double, 2> now = env.direction();
    if (t % 100 == 0) {
      EXPECT_NE(now, z) << "step " << t << ": a new direction every 100 steps";
    } else {
      EXPECT_EQ(now, z) << "step " << t;
    }
    EXPECT_FLOAT_EQ(obs[27], static_cast<float>(now[0]));
    z = now;
  }
}

TEST(AntXyEnvTest, AnUnhealthyAntTerminatesAndAStandingOneRunsToTheLimit) {
  auto made = MustMake("ant-xy-v0");
  auto& env = static_cast<AntXyEnv&>(*made);
  std::vector<float> obs(29), zero(8, 0.0f);
  // Thrown upward out of [0.2, 1.0].
  env.Reset(1, obs.data());
  env.data()->qvel[2] = 8;
  EXPECT_TRUE(env.Step(zero.data(), obs.data()).terminated);
  // Held at 1.3 and let go: still above 1.0 after the step. (Below 0.2 cannot happen on the
  // floor: the torso's radius is 0.25, so a flipped ant lies at about 0.25, healthy as in
  // Gymnasium's Ant.)
  env.Reset(2, obs.data());
  env.data()->qpos[2] = 1.3;
  mj_forward(env.model(), env.data());
  EXPECT_TRUE(env.Step(zero.data(), obs.data()).terminated);
  env.Reset(2, obs.data());
  env.data()->qpos[2] = 0.9;  // the same drop from inside the range: healthy
  mj_forward(env.model(), env.data());
  EXPECT_FALSE(env.Step(zero.data(), obs.data()).terminated);
  // Standing still: healthy until the 1000-step limit.
  env.Reset(3, obs.data());
  int steps = 0;
  StepResult r;
  do {
    r = env.Step(zero.data(), obs.data());
    ++steps;
  } while (!r.terminated && !r.truncated);
  EXPECT_EQ(steps, 1000);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
}

}  // namespace
}  // namespace dfc::actor
