#include "actor/envs/scene_env.h"

#include <algorithm>
#include <cmath>

#include "actor/envs/arm_controller.h"
#include "actor/envs/button_mechanics.h"
#include "actor/envs/cube_env.h"
#include "actor/envs/manip_objects_mjcf.h"
#include "common/check.h"

namespace dfc::actor {
namespace {

constexpr Vec3 kObsCenter = {0.425, 0, 0};
constexpr double kObsPosScale = 10;
constexpr double kDrawerObsScale = 18;
constexpr double kWindowObsScale = 15;
// OGBench's numerical-instability guard: a cube this far outside the workspace is put back.
constexpr double kHealthMargin = 0.2;
constexpr double kPutInDrawerP = 0.3;
constexpr double kDrawerOpenForCube = -0.12;  // a cube target goes into a drawer open past this

SceneLocks MustFindLocks(const mjModel* model) {
  auto locks = SceneLocks::Find(model);
  DFC_CHECK(locks.ok()) << locks.status().message();
  return *locks;
}

int MustSite(const mjModel* m, const char* name) {
  const int id = mj_name2id(m, mjOBJ_SITE, name);
  DFC_CHECK(id >= 0) << "scene model: no site " << name;
  return id;
}

ManipEnvConfig WithModel(ManipEnvConfig config, const std::shared_ptr<mjModel>& own) {
  config.model = own;
  return config;
}

}  // namespace

internal::SceneModelCopy::SceneModelCopy(const mjModel* shared) {
  DFC_CHECK(shared != nullptr);
  own =
      std::shared_ptr<mjModel>(CopyModel(shared).release(), [](mjModel* m) { mj_deleteModel(m); });
}

SceneEnv::SceneEnv(ManipEnvConfig config)
    : internal::SceneModelCopy(config.model.get()),
      ManipEnv(WithModel(std::move(config), own)),
      locks_(MustFindLocks(own.get())),
      buttons_(own.get(), layout()) {
  DFC_CHECK(layout().family == tasks::ManipFamily::kScene && layout().cubes == 1 &&
            layout().buttons == 2 && layout().drawer_and_window)
      << "SceneEnv on the layout " << layout().scene;
  const int body = mj_name2id(own.get(), mjOBJ_BODY, "object_target_0");
  DFC_CHECK(body >= 0 && own->body_mocapid[body] >= 0) << "no mocap body object_target_0";
  mocap_ = own->body_mocapid[body];
  drawer_site_ = MustSite(own.get(), kDrawerHandleSite);
  window_site_ = MustSite(own.get(), kWindowHandleSite);
  drawer_target_site_ = MustSite(own.get(), kDrawerTargetSite);
  window_target_site_ = MustSite(own.get(), kWindowTargetSite);
  const int drawer = mj_name2id(own.get(), mjOBJ_JOINT, kDrawerJoint);
  const int window = mj_name2id(own.get(), mjOBJ_JOINT, kWindowJoint);
  DFC_CHECK(own->jnt_qposadr[drawer] == layout().DrawerQpos() &&
            own->jnt_qposadr[window] == layout().WindowQpos())
      << "the drawer / window joints are not where the scene layout puts them";
}

double SceneEnv::drawer_damping() const { return own->dof_damping[locks_.drawer_dof()]; }
double SceneEnv::window_damping() const { return own->dof_damping[locks_.window_dof()]; }

Vec3 SceneEnv::SiteXpos(int site) const {
  const double* p = data()->site_xpos + 3 * site;
  return {p[0], p[1], p[2]};
}

void SceneEnv::SetCube(const Vec3& pos, double yaw) {
  double* q = mutable_data()->qpos + layout().CubeQpos(0);
  for (int k = 0; k < 3; ++k) q[k] = pos[k];
  q[3] = std::cos(yaw / 2);
  q[4] = 0;
  q[5] = 0;
  q[6] = std::sin(yaw / 2);
}

void SceneEnv::SetCubeTarget(const Vec3& pos, double yaw) {
  mjData* d = mutable_data();
  for (int k = 0; k < 3; ++k) d->mocap_pos[3 * mocap_ + k] = pos[k];
  d->mocap_quat[4 * mocap_ + 0] = std::cos(yaw / 2);
  d->mocap_quat[4 * mocap_ + 1] = 0;
  d->mocap_quat[4 * mocap_ + 2] = 0;
  d->mocap_quat[4 * mocap_ + 3] = std::sin(yaw / 2);
}

// The target sites sit in joint-less copies of the slides' frames: their site y (drawer) / x
// (window) is the target q, as OGBench writes them. Only this env's model copy changes.
void SceneEnv::SetDrawerTarget(double q) { own->site_pos[3 * drawer_target_site_ + 1] = q; }
void SceneEnv::SetWindowTarget(double q) { own->site_pos[3 * window_target_site_ + 0] = q; }

void SceneEnv::ApplyLocks() { locks_.Apply(button_states(), own.get()); }

void SceneEnv::PlaceObjectsAtGoal(const tasks::ManipTask& task) {
  const Vec3 goal = {task.cube_goal[0][0], task.cube_goal[0][1], task.cube_goal[0][2]};
  SetCube(goal, 0);
  SetCubeTarget(goal, 0);
  for (int i = 0; i < 2; ++i) button_states()[i] = task.button_goal[i];
  ApplyLocks();
  mjData* d = mutable_data();
  d->qpos[layout().DrawerQpos()] = task.drawer_goal;
  d->qpos[layout().WindowQpos()] = task.window_goal;
}

void SceneEnv::PlaceObjectsForTask(const tasks::ManipTask& task) {
  Vec3 pos = {task.cube_init[0][0], task.cube_init[0][1], task.cube_init[0][2]};
  pos[0] += rng().Uniform(-0.01, 0.01);
  pos[1] += rng().Uniform(-0.01, 0.01);
  SetCube(pos, rng().Uniform(0, 2 * M_PI));
  SetCubeTarget({task.cube_goal[0][0], task.cube_goal[0][1], task.cube_goal[0][2]}, 0);
  for (int i = 0; i < 2; ++i) {
    button_states()[i] = task.button_init[i];
    target_button_states_[i] = task.button_goal[i];
  }
  ApplyLocks();
  mjData* d = mutable_data();
  d->qpos[layout().DrawerQpos()] =
      std::clamp(task.drawer_init + rng().Uniform(-0.01, 0.01), kDrawerOpenQ, 0.0);
  target_drawer_q_ = task.drawer_goal;
  SetDrawerTarget(task.drawer_goal);
  d->qpos[layout().WindowQpos()] =
      std::clamp(task.window_init + rng().Uniform(-0.01, 0.01), 0.0, kWindowOpenQ);
  target_window_q_ = task.window_goal;
  SetWindowTarget(task.window_goal);
}

void SceneEnv::PlaceObjectsForCollection() {
  const double x = rng().Uniform(kSceneXyLo[0], kSceneXyHi[0]);
  const double y = rng().Uniform(kSceneXyLo[1], kSceneXyHi[1]);
  SetCube({x, y, 0.02}, rng().Uniform(0, 2 * M_PI));
  for (int i = 0; i < 2; ++i) button_states()[i] = rng().UniformDouble() < 0.5 ? 0 : 1;
  ApplyLocks();
  mjData* d = mutable_data();
  d->qpos[layout().DrawerQpos()] = rng().Uniform(kDrawerOpenQ, 0);
  d->qpos[layout().WindowQpos()] = rng().Uniform(0, kWindowOpenQ);
  // OGBench's initial target state (its env keeps the last episode's; ours starts afresh).
  target_ = ManipTarget::kCube;
  target_button_ = 0;
  target_button_states_ = {0, 0};
  target_drawer_q_ = 0;
  target_window_q_ = 0;
  SetDrawerTarget(0);
  SetWindowTarget(0);
}

bool SceneEnv::InDrawer(const Vec3& pos) const {
  const double yh = data()->site_xpos[3 * drawer_site_ + 1];
  return pos[0] >= 0.21 && pos[0] <= 0.45 && pos[1] >= yh - 0.27 && pos[1] <= yh - 0.07 &&
         pos[2] >= 0 && pos[2] <= 0.15;
}

// The target lives in the members (and the mocap marker, the target sites); FillObjectInfo, which
// the base calls next, copies it into info.
void SceneEnv::SampleNewTarget(double /*p_stack: one cube never stacks*/, ManipInfo* /*info*/) {
  const double* cube = data()->qpos + layout().CubeQpos(0);
  const bool cube_free = !InDrawer({cube[0], cube[1], cube[2]});
  const double weights[4] = {cube_free ? 1.0 : 0.0, 1.0, button_states()[0] == 0 ? 0.25 : 1.0,
                             button_states()[1] == 0 ? 0.25 : 1.0};
  double total = 0;
  for (double w : weights) total += w;
  double u = rng().UniformDouble() * total;
  int kind = 0;
  while (kind < 3 && u >= weights[kind]) u -= weights[kind++];
  while (weights[kind] == 0) ++kind;  // u landed on the edge of an empty slot

  const double drawer_q = data()->qpos[layout().DrawerQpos()];
  const double window_q = data()->qpos[layout().WindowQpos()];
  switch (kind) {
    case 0: {
      target_ = ManipTarget::kCube;
      Vec3 tar;
      // OGBench draws the 0.3 only when the drawer is open enough (Python's `and`).
      if (drawer_q < kDrawerOpenForCube && rng().UniformDouble() < kPutInDrawerP) {
        tar = kDrawerCenter;
        tar[0] += rng().Uniform(-0.005, 0.005);
        tar[1] += rng().Uniform(-0.005, 0.005);
      } else {
        tar = {rng().Uniform(kSceneXyLo[0], kSceneXyHi[0]),
               rng().Uniform(kSceneXyLo[1], kSceneXyHi[1]), 0.02};
      }
      SetCubeTarget(tar, rng().Uniform(0, 2 * M_PI));
      break;
    }
    case 1:
      target_ = ManipTarget::kButton;
      target_button_ = rng().UniformDouble() < 0.5 ? 0 : 1;
      target_button_states_[target_button_] = 1 - button_states()[target_button_];
      break;
    case 2:
      target_ = ManipTarget::kDrawer;
      target_drawer_q_ = drawer_q >= -0.08 ? kDrawerOpenQ : 0.0;
      SetDrawerTarget(target_drawer_q_);
      break;
    default:
      target_ = ManipTarget::kWindow;
      target_window_q_ = window_q <= 0.1 ? kWindowOpenQ : 0.0;
      SetWindowTarget(target_window_q_);
      break;
  }
  // The moved target sites' positions (OGBench ends set_new_target with mj_kinematics).
  mj_kinematics(own.get(), mutable_data());
}

void SceneEnv::PostStep() {
  mjData* d = mutable_data();
  if (!collection_mode()) {
    const double* c = d->qpos + layout().CubeQpos(0);
    bool healthy = true;
    for (int k = 0; k < 3; ++k) {
      healthy = healthy && c[k] > kWorkspaceLo[k] - kHealthMargin &&
                c[k] < kWorkspaceHi[k] + kHealthMargin;
    }
    if (!healthy) {
      const double x = rng().Uniform(kSceneXyLo[0], kSceneXyHi[0]);
      const double y = rng().Uniform(kSceneXyLo[1], kSceneXyHi[1]);
      SetCube({x, y, 0.02}, rng().Uniform(0, 2 * M_PI));
      for (int k = 0; k < 6; ++k) d->qvel[layout().CubeQvel(0) + k] = 0;
      mj_forward(own.get(), d);
    }
  }
  ApplyButtonPresses(ButtonRule{2, 0, 0}, buttons_.Q(prev_qpos()), buttons_.Q(d->qpos),
                     button_states());
  ApplyLocks();
}

void SceneEnv::WriteObjectObs(float* obs) const {
  const mjData* d = data();
  const double* q = d->qpos + layout().CubeQpos(0);
  for (int k = 0; k < 3; ++k) obs[k] = static_cast<float>((q[k] - kObsCenter[k]) * kObsPosScale);
  for (int k = 0; k < 4; ++k) obs[3 + k] = static_cast<float>(q[3 + k]);
  const double yaw = QuatYaw(q + 3);
  obs[7] = static_cast<float>(std::cos(yaw));
  obs[8] = static_cast<float>(std::sin(yaw));
  buttons_.WriteObs(d, button_states(), obs + 9);
  float* s = obs + 9 + 2 * kButtonObsDim;
  s[0] = static_cast<float>(d->qpos[layout().DrawerQpos()] * kDrawerObsScale);
  s[1] = static_cast<float>(d->qvel[layout().DrawerQvel()]);
  s[2] = static_cast<float>(d->qpos[layout().WindowQpos()] * kWindowObsScale);
  s[3] = static_cast<float>(d->qvel[layout().WindowQvel()]);
}

void SceneEnv::FillObjectInfo(ManipInfo* info) const {
  const mjData* d = data();
  info->cubes = 1;
  const double* q = d->qpos + layout().CubeQpos(0);
  info->cube_pos[0] = {q[0], q[1], q[2]};
  info->cube_quat[0] = {q[3], q[4], q[5], q[6]};
  const double yaw = QuatYaw(q + 3);
  info->cube_yaw[0] = yaw < 0 ? yaw + 2 * M_PI : yaw;  // [0, 2 pi), OGBench's get_yaw
  buttons_.FillInfo(d, button_states(), info);
  info->drawer_q = d->qpos[layout().DrawerQpos()];
  info->window_q = d->qpos[layout().WindowQpos()];
  info->drawer_handle = SiteXpos(drawer_site_);
  info->window_handle = SiteXpos(window_site_);
  info->drawer_handle_yaw = YawOfMat(d->site_xmat + 9 * drawer_site_);
  info->window_handle_yaw = YawOfMat(d->site_xmat + 9 * window_site_);
  // The target (SampleNewTarget's, or the task's goal), with the positions OGBench's info reads
  // from the mocap marker and the sites each time.
  info->target = target_;
  info->target_cube = 0;
  const double* m = d->mocap_pos + 3 * mocap_;
  info->target_cube_pos = {m[0], m[1], m[2]};
  info->target_cube_yaw = QuatYaw(d->mocap_quat + 4 * mocap_);
  info->target_button = target_button_;
  info->target_button_state = static_cast<int>(target_button_states_[target_button_]);
  info->target_button_top = buttons_.Top(d, target_button_);
  info->target_drawer_q = target_drawer_q_;
  info->target_window_q = target_window_q_;
  info->target_drawer_handle = SiteXpos(drawer_target_site_);
  info->target_window_handle = SiteXpos(window_target_site_);
}

}  // namespace dfc::actor
