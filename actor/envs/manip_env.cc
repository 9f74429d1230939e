#include "actor/envs/manip_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "actor/envs/manip_robot_mjcf.h"
#include "common/check.h"

namespace dfc::actor {
namespace {

constexpr Vec3 kObsCenter = {0.425, 0, 0};
constexpr double kObsPosScale = 10;
constexpr double kObsGripperScale = 3;

// initialize_arm's pinch position bounds per family (OGBench's arm sampling bounds).
void ArmBounds(tasks::ManipFamily family, Vec3* lo, Vec3* hi) {
  switch (family) {
    case tasks::ManipFamily::kCube:
      *lo = {0.25, -0.35, 0.2};
      *hi = {0.6, 0.35, 0.35};
      return;
    case tasks::ManipFamily::kScene:
      *lo = {0.25, -0.2, 0.2};
      *hi = {0.6, 0.2, 0.35};
      return;
    case tasks::ManipFamily::kPuzzle:
      *lo = {0.25, -0.2, 0.2};
      *hi = {0.6, 0.2, 0.25};
      return;
  }
}

}  // namespace

ManipEnv::ManipEnv(ManipEnvConfig config)
    : layout_(config.layout),
      task_(config.task),
      task_spec_(&tasks::ManipTaskOf(*config.layout, config.task)),
      rule_{config.layout, task_spec_},
      options_(config.options),
      model_(std::move(config.model)),
      data_(MakeData(model_.get())),
      controller_(model_.get(), std::move(config.arm_model)) {
  DFC_CHECK(model_->nq == layout_->qpos_dim && model_->nv == layout_->qvel_dim &&
            model_->nu == kArmActuators + 1)
      << "ManipEnv " << config.name << ": the model does not match the layout " << layout_->scene;
  DFC_CHECK(layout_->qpos_dim <= kMaxManipQpos && layout_->buttons <= kMaxButtons);
  env_spec_.name = config.name;
  env_spec_.obs_dim = layout_->obs_dim;
  env_spec_.action_dim = 5;
  env_spec_.qpos_dim = layout_->qpos_dim;
  env_spec_.qvel_dim = layout_->qvel_dim;
  env_spec_.max_episode_steps =
      options_.max_episode_steps > 0 ? options_.max_episode_steps : layout_->max_episode_steps;
  right_pad_body_ = mj_name2id(model_.get(), mjOBJ_BODY, kRightPadBody);
  pinch_site_ = mj_name2id(model_.get(), mjOBJ_SITE, kPinchSite);
  DFC_CHECK(right_pad_body_ >= 0 && pinch_site_ >= 0);
  InstallMujocoHandlers();
}

Vec3 ManipEnv::PinchPos() const {
  const double* p = data_->site_xpos + 3 * pinch_site_;
  return {p[0], p[1], p[2]};
}

double ManipEnv::PinchYaw() const { return YawOfMat(data_->site_xmat + 9 * pinch_site_); }

void ManipEnv::ResetCommon(std::uint64_t seed) {
  rng_ = Rng(seed);
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  // mj_resetData also zeroes cfrc_ext: the first observation's contact feature is 0 (where the
  // task-mode goal steps below do not leave their own).
  mj_resetData(m, d);
  mj_forward(m, d);
  for (int j = 0; j < kArmJoints; ++j) d->qpos[j] = kArmHome[j];
  mj_kinematics(m, d);
  button_states_.fill(0);
  steps_ = 0;
  done_ = false;
  success_ = false;
}

void ManipEnv::InitializeArm() {
  Vec3 lo, hi, pos;
  ArmBounds(layout_->family, &lo, &hi);
  for (int k = 0; k < 3; ++k) pos[k] = rng_.Uniform(lo[k], hi[k]);
  const double yaw = rng_.Uniform(-M_PI, M_PI);
  double q[kArmJoints];
  controller_.SolvePinchPose(pos, yaw, q);
  mjData* d = data_.get();
  for (int j = 0; j < kArmJoints; ++j) d->qpos[j] = q[j];
  mj_forward(model_.get(), d);
}

void ManipEnv::Reset(std::uint64_t seed, float* obs) {
  ResetCommon(seed);
  collection_ = false;
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  // OGBench's task reset first builds the goal state to photograph it: a random arm, the objects
  // at the goal, a few random steps. The episode does not start there (qpos / qvel are put back),
  // but those steps leave what the restore does not touch: the time (0.05 s per step), ctrl, and
  // cfrc_ext (so the first contact feature is theirs, in practice 0: the gripper does not close
  // in 0.1 s). We take the same steps for that reason; the goal observation itself is not kept
  // (singletask episodes have no goal input).
  std::memcpy(saved_qpos_.data(), d->qpos, sizeof(double) * m->nq);
  std::memcpy(saved_qvel_.data(), d->qvel, sizeof(double) * m->nv);
  InitializeArm();
  PlaceObjectsAtGoal(*task_spec_);
  mj_forward(m, d);
  for (int s = 0; s < GoalSteps(); ++s) {
    double a[5];
    for (double& v : a) v = rng_.Uniform(-1, 1);
    if (GoalStepsCloseGripper()) a[4] = 1;
    if (!Advance(a)) break;  // refused: MuJoCo reset the data; the restore below still holds
  }
  std::memcpy(d->qpos, saved_qpos_.data(), sizeof(double) * m->nq);
  std::memcpy(d->qvel, saved_qvel_.data(), sizeof(double) * m->nv);
  InitializeArm();
  PlaceObjectsForTask(*task_spec_);
  FinishReset(obs);
}

void ManipEnv::ResetForCollection(std::uint64_t seed, float* obs) {
  ResetCommon(seed);
  collection_ = true;
  InitializeArm();
  PlaceObjectsForCollection();
  SampleNewTarget(0.5, &info_);
  FinishReset(obs);
}

void ManipEnv::FinishReset(float* obs) {
  SavePreStep();
  mj_forward(model_.get(), data_.get());
  PostStep();
  // OGBench's env.reset ends with another mj_forward, whatever the env's post_step did.
  mj_forward(model_.get(), data_.get());
  success_ = false;  // OGBench forces it: step 1 never terminates
  FillInfo();
  WriteObs(obs);
}

void ManipEnv::SetNewTarget(double p_stack) {
  DFC_CHECK(collection_) << "SetNewTarget is for data collection: reset with ResetForCollection";
  SampleNewTarget(p_stack, &info_);
  FillInfo();
}

void ManipEnv::SavePreStep() {
  const mjData* d = data_.get();
  std::memcpy(prev_qpos_.data(), d->qpos, sizeof(double) * model_->nq);
  std::memcpy(prev_qvel_.data(), d->qvel, sizeof(double) * model_->nv);
  prev_button_states_ = button_states_;
}

bool ManipEnv::Advance(const double* action) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  controller_.SetControl(action, d);
  SavePreStep();
  const int warnings_before = BadStateWarnings(d);
  for (int s = 0; s < kManipSubsteps; ++s) {
    mj_step(m, d);
    if (BadStateWarnings(d) != warnings_before) {
      std::memcpy(d->qpos, prev_qpos_.data(), sizeof(double) * m->nq);
      std::memcpy(d->qvel, prev_qvel_.data(), sizeof(double) * m->nv);
      button_states_ = prev_button_states_;
      mj_forward(m, d);
      return false;
    }
  }
  mj_rnePostConstraint(m, d);  // cfrc_ext, for the contact feature
  PostStep();
  // The cube envs skip this: site_xpos / xmat stay those of the last substep's start.
  if (FreshKinematicsAfterStep()) mj_forward(m, d);
  return true;
}

int ManipEnv::Satisfied() const { return rule_.Satisfied(data_->qpos, button_states_.data()); }

bool ManipEnv::AllSatisfied() const { return Satisfied() == rule_.subtasks(); }

StepResult ManipEnv::Step(const float* action, float* obs) {
  DFC_CHECK(!done_) << "Step after the end of an episode: call Reset first";
  StepResult result;
  if (!collection_) {
    // OGBench's 'pre' timing: judged on the state before the action.
    result.success = success_;
    result.reward = static_cast<float>(Satisfied() - rule_.subtasks());
    result.terminated = result.success && options_.terminate_at_goal;
  }
  double a[5];
  bool finite = true;
  for (int k = 0; k < 5; ++k) {
    finite = finite && std::isfinite(action[k]);
    a[k] = std::clamp(static_cast<double>(action[k]), -1.0, 1.0);
  }
  const bool refused = !finite || !Advance(a);
  ++steps_;
  if (refused) {
    ++warnings_;
    result.truncated = true;
  } else if (!collection_) {
    success_ = AllSatisfied();
  }
  if (!result.terminated && steps_ >= env_spec_.max_episode_steps) result.truncated = true;
  done_ = result.terminated || result.truncated;
  FillInfo();
  WriteObs(obs);
  return result;
}

void ManipEnv::FillInfo() {
  const mjData* d = data_.get();
  info_.pinch_pos = PinchPos();
  info_.yaw = PinchYaw();
  info_.opening = std::clamp(d->qpos[kRightDriverQpos] / 0.8, 0.0, 1.0);
  const double* f = d->cfrc_ext + 6 * right_pad_body_;
  double norm = 0;
  for (int k = 0; k < 6; ++k) norm += f[k] * f[k];
  info_.contact = std::clamp(std::sqrt(norm) / 50, 0.0, 1.0);
  info_.time = d->time;
  FillObjectInfo(&info_);
}

void ManipEnv::WriteObs(float* obs) const {
  const mjData* d = data_.get();
  for (int j = 0; j < kArmJoints; ++j) {
    obs[j] = static_cast<float>(d->qpos[j]);
    obs[kArmJoints + j] = static_cast<float>(d->qvel[j]);
  }
  for (int k = 0; k < 3; ++k) {
    obs[12 + k] = static_cast<float>((info_.pinch_pos[k] - kObsCenter[k]) * kObsPosScale);
  }
  obs[15] = static_cast<float>(std::cos(info_.yaw));
  obs[16] = static_cast<float>(std::sin(info_.yaw));
  obs[17] = static_cast<float>(kObsGripperScale * info_.opening);
  obs[18] = static_cast<float>(info_.contact);
  WriteObjectObs(obs + kManipProprioDim);
}

void ManipEnv::GetQpos(float* qpos) const {
  for (int i = 0; i < model_->nq; ++i) qpos[i] = static_cast<float>(data_->qpos[i]);
}

void ManipEnv::GetQvel(float* qvel) const {
  for (int i = 0; i < model_->nv; ++i) qvel[i] = static_cast<float>(data_->qvel[i]);
}

void ManipEnv::GetPrevQpos(float* qpos) const {
  for (int i = 0; i < model_->nq; ++i) qpos[i] = static_cast<float>(prev_qpos_[i]);
}

void ManipEnv::GetPrevQvel(float* qvel) const {
  for (int i = 0; i < model_->nv; ++i) qvel[i] = static_cast<float>(prev_qvel_[i]);
}

void ManipEnv::GetButtonStates(std::int64_t* states) const {
  for (int i = 0; i < layout_->buttons; ++i) states[i] = button_states_[i];
}

void ManipEnv::GetPrevButtonStates(std::int64_t* states) const {
  for (int i = 0; i < layout_->buttons; ++i) states[i] = prev_button_states_[i];
}

}  // namespace dfc::actor
