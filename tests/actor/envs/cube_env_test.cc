// The cube envs (actor/envs/cube_env.h) on the ManipEnv base against OGBench's semantics
// (docs/tasks.md, "The manipulation tasks"): observation sizes, the task-mode reset of every
// task, success and reward judged before the action ('pre') with success false right after a
// reset, the one-substep-stale effector pose, the contact feature 0 after reset, the data-
// collection targets, the arm tracking a held target, the gripper lifting a cube, and Reset /
// Step without allocation.
#include "actor/envs/cube_env.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "actor/envs/manip_robot_mjcf.h"
#include "actor/envs/registry.h"
#include "common/tasks/manip_tasks.h"
#include "tests/support/alloc_counter.h"

namespace dfc::actor {
namespace {

std::unique_ptr<ManipEnv> MustEnv(const std::string& scene, int task, ManipEnvOptions o = {}) {
  const tasks::ManipLayout* layout = tasks::FindManipLayout(scene);
  EXPECT_NE(layout, nullptr) << scene;
  auto env = MakeManipEnvFor(scene + "-play-singletask-task" + std::to_string(task) + "-v0",
                             *layout, task, o);
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::move(env).value();
}

const char* kCubeScenes[] = {"cube-single", "cube-double", "cube-triple", "cube-quadruple"};

// Drives the pinch toward `target` (a[0:3] = (target - pinch) / 0.05, clipped) with gripper
// command `grip`, for `steps` env steps.
void DriveTo(ManipEnv& env, const Vec3& target, double grip, int steps, float* obs) {
  for (int s = 0; s < steps; ++s) {
    float a[5] = {0, 0, 0, 0, static_cast<float>(grip)};
    for (int k = 0; k < 3; ++k) {
      a[k] =
          static_cast<float>(std::clamp((target[k] - env.info().pinch_pos[k]) / 0.05, -1.0, 1.0));
    }
    env.Step(a, obs);
  }
}

void PutCube(ManipEnv& env, int i, const Vec3& pos) {
  double* q = env.data()->qpos + env.layout().CubeQpos(i);
  for (int k = 0; k < 3; ++k) q[k] = pos[k];
  q[3] = 1;
  q[4] = q[5] = q[6] = 0;
  double* v = env.data()->qvel + env.layout().CubeQvel(i);
  for (int k = 0; k < 6; ++k) v[k] = 0;
  mj_forward(env.model(), env.data());
}

TEST(CubeEnvTest, TheRegistryMakesEveryCubeNameWithItsTask) {
  auto env = MakeEnv("cube-double-play-singletask-task1-v0");
  ASSERT_TRUE(env.ok()) << env.status().message();
  EXPECT_EQ((*env)->spec().obs_dim, 37);
  EXPECT_EQ((*env)->spec().name, "cube-double-play-singletask-task1-v0");
  auto plain = MakeManipEnv("cube-triple-noisy-singletask-v0");  // OGBench's default: task 2
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  EXPECT_EQ((*plain)->task(), 2);
  EXPECT_EQ((*plain)->layout().cubes, 3);
  auto task5 = MakeManipEnv("cube-single-play-singletask-task5-v0");
  ASSERT_TRUE(task5.ok());
  EXPECT_EQ((*task5)->task(), 5);
  EXPECT_EQ(EnvSubsteps("cube-single-play-singletask-task5-v0"), 25);
  auto model = EnvModel("cube-quadruple-play-v0");
  ASSERT_TRUE(model.ok());
  EXPECT_EQ((*model)->nq, 42);
  // One model per layout, shared.
  auto again = EnvModel("cube-quadruple-noisy-singletask-task3-v0");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(model->get(), again->get());
  EXPECT_FALSE(MakeManipEnv("pointmaze-medium-navigate-singletask-task1-v0").ok());
}

TEST(CubeEnvTest, ObservationAndStateSizesAreOgbenchs) {
  const int dims[] = {28, 37, 46, 55};
  const int nq[] = {21, 28, 35, 42};
  const int nv[] = {20, 26, 32, 38};
  const int steps[] = {200, 500, 1000, 1000};
  for (int c = 0; c < 4; ++c) {
    auto env = MustEnv(kCubeScenes[c], 1);
    EXPECT_EQ(env->spec().obs_dim, dims[c]);
    EXPECT_EQ(env->spec().action_dim, 5);
    EXPECT_EQ(env->spec().qpos_dim, nq[c]);
    EXPECT_EQ(env->spec().qvel_dim, nv[c]);
    EXPECT_EQ(env->spec().max_episode_steps, steps[c]);
    std::vector<float> obs(dims[c] + 1, 123.f);
    env->Reset(1, obs.data());
    EXPECT_EQ(obs[dims[c]], 123.f) << "wrote past obs_dim";
    // Proprio prefix against the state.
    const mjData* d = env->data();
    for (int j = 0; j < 6; ++j) {
      EXPECT_FLOAT_EQ(obs[j], static_cast<float>(d->qpos[j]));
      EXPECT_FLOAT_EQ(obs[6 + j], static_cast<float>(d->qvel[j]));
    }
    const Vec3 p = env->info().pinch_pos;
    EXPECT_NEAR(obs[12], (p[0] - 0.425) * 10, 1e-5);
    EXPECT_NEAR(obs[13], p[1] * 10, 1e-5);
    EXPECT_NEAR(obs[14], p[2] * 10, 1e-5);
    EXPECT_NEAR(obs[15] * obs[15] + obs[16] * obs[16], 1, 1e-5);
    EXPECT_NEAR(obs[17], 3 * std::clamp(d->qpos[6] / 0.8, 0.0, 1.0), 1e-6);
    // Cube blocks: scaled position, raw quaternion, cos / sin yaw.
    for (int i = 0; i < env->layout().cubes; ++i) {
      const double* q = d->qpos + env->layout().CubeQpos(i);
      const float* o = obs.data() + 19 + 9 * i;
      EXPECT_NEAR(o[0], (q[0] - 0.425) * 10, 1e-5);
      EXPECT_NEAR(o[1], q[1] * 10, 1e-5);
      EXPECT_NEAR(o[2], q[2] * 10, 1e-5);
      for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(o[3 + k], static_cast<float>(q[3 + k]));
      const double yaw = 2 * std::atan2(q[6], q[3]);  // a pure yaw after reset
      EXPECT_NEAR(o[7], std::cos(yaw), 1e-5);
      EXPECT_NEAR(o[8], std::sin(yaw), 1e-5);
    }
  }
}

TEST(CubeEnvTest, TaskResetPutsEachCubeNearItsInitAndTheArmInItsBounds) {
  for (const char* scene : kCubeScenes) {
    for (int task = 1; task <= 5; ++task) {
      auto env = MustEnv(scene, task);
      const tasks::ManipTask& t = tasks::ManipTaskOf(env->layout(), task);
      std::vector<float> obs(env->spec().obs_dim);
      for (std::uint64_t seed = 0; seed < 3; ++seed) {
        env->Reset(seed, obs.data());
        const ManipInfo& info = env->info();
        for (int i = 0; i < env->layout().cubes; ++i) {
          const Vec3& p = info.cube_pos[i];
          EXPECT_LE(std::abs(p[0] - t.cube_init[i][0]), 0.01) << scene << task;
          EXPECT_LE(std::abs(p[1] - t.cube_init[i][1]), 0.01) << scene << task;
          EXPECT_DOUBLE_EQ(p[2], t.cube_init[i][2]) << scene << task;
          EXPECT_NEAR(info.cube_quat[i][1], 0, 1e-12);  // a yaw only
          EXPECT_NEAR(info.cube_quat[i][2], 0, 1e-12);
        }
        // initialize_arm: pinch ~ U([.25, .6] x [-.35, .35] x [.2, .35]), solved by the IK.
        EXPECT_GE(info.pinch_pos[0], 0.25 - 1e-3);
        EXPECT_LE(info.pinch_pos[0], 0.6 + 1e-3);
        EXPECT_GE(info.pinch_pos[1], -0.35 - 1e-3);
        EXPECT_LE(info.pinch_pos[1], 0.35 + 1e-3);
        EXPECT_GE(info.pinch_pos[2], 0.2 - 1e-3);
        EXPECT_LE(info.pinch_pos[2], 0.35 + 1e-3);
        EXPECT_NEAR(
            env->data()->site_xmat[9 * mj_name2id(env->model(), mjOBJ_SITE, kPinchSite) + 8], -1,
            1e-3);  // gripper down
        // The gripper open, at rest; the two goal steps advanced the clock by 0.1 s.
        EXPECT_DOUBLE_EQ(env->data()->qpos[6], 0);
        for (int v = 0; v < env->model()->nv; ++v) EXPECT_DOUBLE_EQ(env->data()->qvel[v], 0);
        EXPECT_NEAR(info.time, 0.1, 1e-9);
        EXPECT_EQ(env->episode_step(), 0);
      }
    }
  }
}

TEST(CubeEnvTest, ResetIsAPureFunctionOfTheSeed) {
  auto env = MustEnv("cube-double", 2);
  std::vector<float> a(37), b(37), c(37);
  env->Reset(5, a.data());
  env->Reset(6, c.data());
  env->Reset(5, b.data());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(CubeEnvTest, SuccessAndRewardAreJudgedBeforeTheAction) {
  auto env = MustEnv("cube-single", 2);  // (.35, 0) -> (.5, 0)
  std::vector<float> obs(28);
  const float zero[5] = {0, 0, 0, 0, 0};
  env->Reset(3, obs.data());
  StepResult r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, -1);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.terminated);
  // Dropped from 4.5 cm above its goal (outside 0.04), it falls 1.2 cm within one step (inside):
  // the step that brings it in is judged on the state before it.
  PutCube(*env, 0, {0.5, 0, 0.02 + 0.045});
  r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, -1);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.terminated);
  ASSERT_LT(std::hypot(env->info().cube_pos[0][0] - 0.5, env->info().cube_pos[0][2] - 0.02), 0.04);
  r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, 0);
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
}

TEST(CubeEnvTest, SuccessIsFalseRightAfterResetEvenAtTheGoal) {
  auto env = MustEnv("cube-double", 1);
  const tasks::ManipTask& t = tasks::ManipTaskOf(env->layout(), 1);
  std::vector<float> obs(37);
  const float zero[5] = {0, 0, 0, 0, 0};
  env->Reset(4, obs.data());
  for (int i = 0; i < 2; ++i) PutCube(*env, i, {t.cube_goal[i][0], t.cube_goal[i][1], 0.02});
  StepResult r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, 0);  // the reward reads the state...
  EXPECT_FALSE(r.success);       // ...the success flag is OGBench's, forced false by the reset
  EXPECT_FALSE(r.terminated);
  r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, 0);
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.terminated);
  // One cube off its goal: reward = satisfied - subtasks = -1.
  env->Reset(4, obs.data());
  PutCube(*env, 0, {t.cube_goal[0][0], t.cube_goal[0][1], 0.02});
  r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, -1);
}

TEST(CubeEnvTest, EpisodesTruncateAtTheLayoutsLength) {
  ManipEnvOptions o;
  o.max_episode_steps = 7;
  auto env = MustEnv("cube-single", 1, o);
  std::vector<float> obs(28);
  const float zero[5] = {0, 0, 0, 0, 0};
  env->Reset(0, obs.data());
  StepResult r;
  for (int s = 0; s < 7; ++s) r = env->Step(zero, obs.data());
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(env->episode_step(), 7);
}

// Arm joint positions one substep before the current state (semi-implicit Euler:
// q_n = q_{n+1} - dt q'_{n+1} for hinges), through the forward kinematics of a scratch mjData.
Vec3 PinchAt(const mjModel* m, const mjData* src, double back_dt) {
  DataPtr d = MakeData(m);
  mj_copyData(d.get(), m, src);
  for (int j = 0; j < m->nv && j < 6; ++j) d->qpos[j] -= back_dt * src->qvel[j];
  // The gripper joints too (all hinges up to the cubes' free joints).
  for (int j = 6; j < 14; ++j) d->qpos[j] -= back_dt * src->qvel[j];
  mj_kinematics(m, d.get());
  const int site = mj_name2id(m, mjOBJ_SITE, kPinchSite);
  return {d->site_xpos[3 * site], d->site_xpos[3 * site + 1], d->site_xpos[3 * site + 2]};
}

TEST(CubeEnvTest, EffectorPoseIsOneSubstepStaleAfterAStep) {
  auto env = MustEnv("cube-single", 1);
  std::vector<float> obs(28);
  env->ResetForCollection(2, obs.data());
  const float move[5] = {1, -1, 0.5, 1, 0};
  env->Step(move, obs.data());
  const Vec3 seen = env->info().pinch_pos;
  const Vec3 now = PinchAt(env->model(), env->data(), 0);
  const Vec3 before = PinchAt(env->model(), env->data(), kManipTimestep);
  double stale = 0, fresh = 0;
  for (int k = 0; k < 3; ++k) {
    stale = std::max(stale, std::abs(seen[k] - before[k]));
    fresh = std::max(fresh, std::abs(seen[k] - now[k]));
  }
  EXPECT_LT(stale, 1e-9) << "the observed pinch is not the last substep's start";
  EXPECT_GT(fresh, 1e-4) << "the arm should be moving";
  EXPECT_NEAR(obs[12], (seen[0] - 0.425) * 10, 1e-5);
}

TEST(CubeEnvTest, ContactFeatureIsZeroAfterReset) {
  auto env = MustEnv("cube-single", 1);
  std::vector<float> obs(28);
  env->ResetForCollection(1, obs.data());
  const float close[5] = {0, 0, 0, 0, 1};
  for (int s = 0; s < 30; ++s) env->Step(close, obs.data());
  // Closed on nothing, the pads press on each other.
  EXPECT_GT(env->info().contact, 0.1);
  EXPECT_NEAR(obs[17], 2.93, 0.03);
  env->ResetForCollection(1, obs.data());
  EXPECT_EQ(obs[18], 0.f);
  for (int s = 0; s < 30; ++s) env->Step(close, obs.data());
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    env->Reset(seed, obs.data());
    EXPECT_EQ(obs[18], 0.f) << seed;
  }
}

TEST(CubeEnvTest, CollectionTargetsStackOrSpreadAsPStackSays) {
  auto env = MustEnv("cube-double", 1);
  std::vector<float> obs(37);
  int stacked = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    env->ResetForCollection(seed, obs.data());
    EXPECT_EQ(env->info().target, ManipTarget::kCube);
    for (int i = 0; i < 2; ++i) {
      EXPECT_DOUBLE_EQ(env->info().cube_pos[i][2], 0.02);
      EXPECT_GE(env->info().cube_pos[i][0], 0.3);
      EXPECT_LE(env->info().cube_pos[i][0], 0.55);
      EXPECT_GE(env->info().cube_pos[i][1], -0.3);
      EXPECT_LE(env->info().cube_pos[i][1], 0.3);
    }
    env->SetNewTarget(1.0);  // both cubes on the floor, apart: both are top cubes -> stack
    const int t = env->info().target_cube;
    const int other = 1 - t;
    const Vec3& tar = env->info().target_cube_pos;
    if (std::hypot(env->info().cube_pos[0][0] - env->info().cube_pos[1][0],
                   env->info().cube_pos[0][1] - env->info().cube_pos[1][1]) >= 0.02) {
      EXPECT_DOUBLE_EQ(tar[0], env->info().cube_pos[other][0]);
      EXPECT_DOUBLE_EQ(tar[1], env->info().cube_pos[other][1]);
      EXPECT_DOUBLE_EQ(tar[2], 0.06);
      ++stacked;
    }
    env->SetNewTarget(0.0);
    EXPECT_DOUBLE_EQ(env->info().target_cube_pos[2], 0.02);
    EXPECT_GE(env->info().target_cube_pos[0], 0.3);
    EXPECT_LE(env->info().target_cube_pos[0], 0.55);
  }
  EXPECT_GE(stacked, 15);
  // A cube on top of another hides the lower one: only the upper one can be the target.
  PutCube(*env, 0, {0.4, 0.1, 0.02});
  PutCube(*env, 1, {0.4, 0.1, 0.06});
  for (int n = 0; n < 10; ++n) {
    env->SetNewTarget(0.5);
    EXPECT_EQ(env->info().target_cube, 1);
    EXPECT_DOUBLE_EQ(env->info().target_cube_pos[2], 0.02);  // one top cube: never a stack
  }
}

TEST(CubeEnvTest, ControllerClipsTheTargetToTheWorkspace) {
  auto env = MustEnv("cube-single", 1);
  std::vector<float> obs(28);
  env->ResetForCollection(3, obs.data());
  const float down[5] = {0, 0, -1, 0, 0};
  for (int s = 0; s < 12; ++s) env->Step(down, obs.data());
  EXPECT_DOUBLE_EQ(env->controller().target_pos()[2], 0.02);
  const float out[5] = {1, 1, 1, 0, 0};
  for (int s = 0; s < 12; ++s) env->Step(out, obs.data());
  EXPECT_DOUBLE_EQ(env->controller().target_pos()[0], 0.6);
  EXPECT_DOUBLE_EQ(env->controller().target_pos()[1], 0.35);
  // Turning on: the target yaw stays wrapped into (-pi, pi] and follows psi + 0.3 a[3].
  const float turn[5] = {0, 0, 0, 1, 0};
  // (The wrist follows at about 0.066 rad a step: its PD lags the 0.3 rad the action asks.)
  int crossed = 0;
  for (int s = 0; s < 60; ++s) {
    const double psi = env->info().yaw;
    crossed += psi + 0.3 > M_PI;
    env->Step(turn, obs.data());
    const double t = env->controller().target_yaw();
    EXPECT_GT(t, -M_PI);
    EXPECT_LE(t, M_PI);
    EXPECT_NEAR(std::remainder(t - psi - 0.3, 2 * M_PI), 0, 1e-9);
  }
  EXPECT_GT(crossed, 0) << "the turn should pass pi";
}

// The PD arm has no gravity compensation: it settles a little below and beside its target.
TEST(CubeEnvTest, ArmSettlesOnAHeldTarget) {
  auto env = MustEnv("cube-single", 1);
  std::vector<float> obs(28);
  double worst = 0;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env->ResetForCollection(seed, obs.data());
    const Vec3 p = env->info().pinch_pos;
    const Vec3 target = {std::clamp(p[0] + 0.04, 0.3, 0.55), p[1] - 0.03, p[2] - 0.04};
    DriveTo(*env, target, 0, 20, obs.data());
    double e = 0;
    for (int k = 0; k < 3; ++k) e += std::pow(env->info().pinch_pos[k] - target[k], 2);
    worst = std::max(worst, std::sqrt(e));
  }
  // Measured (5 seeds): 3.2 to 5.3 mm after 20 steps, almost all of it the sag in z under gravity.
  EXPECT_LT(worst, 0.008);
}

TEST(CubeEnvTest, GripperHoldsACubeLiftedTenCentimetres) {
  auto env = MustEnv("cube-single", 1);
  std::vector<float> obs(28);
  env->ResetForCollection(5, obs.data());
  // The cube under the gripper, turned as the gripper is.
  const double yaw = env->info().yaw;
  double* q = env->data()->qpos + env->layout().CubeQpos(0);
  q[0] = 0.425;
  q[1] = 0;
  q[2] = 0.02;
  q[3] = std::cos(yaw / 2);
  q[4] = q[5] = 0;
  q[6] = std::sin(yaw / 2);
  mj_forward(env->model(), env->data());
  DriveTo(*env, {0.425, 0, 0.1}, -1, 20, obs.data());
  DriveTo(*env, {0.425, 0, 0.02}, -1, 15, obs.data());
  DriveTo(*env, {0.425, 0, 0.02}, 1, 10, obs.data());
  EXPECT_GT(env->info().contact, 0.05) << "the pads should press the cube";
  DriveTo(*env, {0.425, 0, 0.12}, 1, 25, obs.data());
  const Vec3& c = env->info().cube_pos[0];
  EXPECT_GT(c[2], 0.11);
  EXPECT_LT(std::hypot(c[0] - env->info().pinch_pos[0], c[1] - env->info().pinch_pos[1]), 0.01);
}

TEST(CubeEnvTest, ResetAndStepAllocateNothing) {
  auto env = MustEnv("cube-quadruple", 3);
  std::vector<float> obs(55);
  const float a[5] = {0.3f, -0.2f, 0.1f, 0.5f, 1};
  env->Reset(0, obs.data());
  env->Step(a, obs.data());
  testing::ScopedAllocCounter counter;
  env->Reset(1, obs.data());
  for (int s = 0; s < 20; ++s) env->Step(a, obs.data());
  env->ResetForCollection(2, obs.data());
  for (int s = 0; s < 20; ++s) env->Step(a, obs.data());
  env->SetNewTarget(0.3);
  EXPECT_EQ(counter.count(), 0);
}

TEST(CubeEnvTest, NonFiniteActionIsRefusedAndTheStatePutBack) {
  auto env = MustEnv("cube-single", 1);
  std::vector<float> obs(28);
  env->Reset(0, obs.data());
  std::vector<float> before(21), after(21);
  env->GetQpos(before.data());
  const float bad[5] = {NAN, 0, 0, 0, 0};
  const StepResult r = env->Step(bad, obs.data());
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(env->simulator_warnings(), 1);
  env->GetQpos(after.data());
  EXPECT_EQ(before, after);
}

}  // namespace
}  // namespace dfc::actor
