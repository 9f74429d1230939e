#include "actor/envs/cube_env.h"

#include <cmath>
#include <string>

#include "common/check.h"

namespace dfc::actor {
namespace {

constexpr Vec3 kObsCenter = {0.425, 0, 0};
constexpr double kObsPosScale = 10;
constexpr double kStackHeight = 0.04;  // a stacked target sits one cube above its base cube
constexpr double kTopXy = 0.02;        // a cube within this xy of a higher one is not on top

}  // namespace

double QuatYaw(const double* q) {
  return std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

CubeEnv::CubeEnv(ManipEnvConfig config) : ManipEnv(std::move(config)), cubes_(layout().cubes) {
  DFC_CHECK(cubes_ >= 1 && cubes_ <= kMaxCubes);
  for (int i = 0; i < cubes_; ++i) {
    const std::string name = "object_target_" + std::to_string(i);
    const int body = mj_name2id(model(), mjOBJ_BODY, name.c_str());
    DFC_CHECK(body >= 0 && model()->body_mocapid[body] >= 0) << "no mocap body " << name;
    mocap_[i] = model()->body_mocapid[body];
  }
}

void CubeEnv::SetCube(int i, const Vec3& pos, double yaw) {
  double* q = mutable_data()->qpos + layout().CubeQpos(i);
  for (int k = 0; k < 3; ++k) q[k] = pos[k];
  q[3] = std::cos(yaw / 2);
  q[4] = 0;
  q[5] = 0;
  q[6] = std::sin(yaw / 2);
}

void CubeEnv::SetTarget(int i, const Vec3& pos, double yaw) {
  mjData* d = mutable_data();
  for (int k = 0; k < 3; ++k) d->mocap_pos[3 * mocap_[i] + k] = pos[k];
  d->mocap_quat[4 * mocap_[i] + 0] = std::cos(yaw / 2);
  d->mocap_quat[4 * mocap_[i] + 1] = 0;
  d->mocap_quat[4 * mocap_[i] + 2] = 0;
  d->mocap_quat[4 * mocap_[i] + 3] = std::sin(yaw / 2);
}

void CubeEnv::PlaceObjectsAtGoal(const tasks::ManipTask& task) {
  for (int i = 0; i < cubes_; ++i) {
    const Vec3 goal = {task.cube_goal[i][0], task.cube_goal[i][1], task.cube_goal[i][2]};
    SetCube(i, goal, 0);
    SetTarget(i, goal, 0);
  }
}

void CubeEnv::PlaceObjectsForTask(const tasks::ManipTask& task) {
  for (int i = 0; i < cubes_; ++i) {
    Vec3 pos = {task.cube_init[i][0], task.cube_init[i][1], task.cube_init[i][2]};
    pos[0] += rng().Uniform(-0.01, 0.01);
    pos[1] += rng().Uniform(-0.01, 0.01);
    SetCube(i, pos, rng().Uniform(0, 2 * M_PI));
    SetTarget(i, {task.cube_goal[i][0], task.cube_goal[i][1], task.cube_goal[i][2]}, 0);
  }
}

void CubeEnv::PlaceObjectsForCollection() {
  for (int i = 0; i < cubes_; ++i) {
    const double x = rng().Uniform(kCubeXyLo[0], kCubeXyHi[0]);
    const double y = rng().Uniform(kCubeXyLo[1], kCubeXyHi[1]);
    SetCube(i, {x, y, 0.02}, rng().Uniform(0, 2 * M_PI));
  }
}

void CubeEnv::SampleNewTarget(double p_stack, ManipInfo* info) {
  const double* qpos = data()->qpos;
  auto pos = [&](int i) { return qpos + layout().CubeQpos(i); };
  std::array<int, kMaxCubes> top{};
  int tops = 0;
  for (int i = 0; i < cubes_; ++i) {
    bool covered = false;
    for (int j = 0; j < cubes_ && !covered; ++j) {
      if (j == i) continue;
      covered = pos(j)[2] > pos(i)[2] &&
                std::hypot(pos(i)[0] - pos(j)[0], pos(i)[1] - pos(j)[1]) < kTopXy;
    }
    if (!covered) top[tops++] = i;
  }
  const int target = top[static_cast<int>(rng().UniformDouble() * tops)];
  Vec3 tar;
  const bool stack = tops >= 2 && rng().UniformDouble() < p_stack;
  if (stack) {
    // Another top cube, uniformly.
    int k = static_cast<int>(rng().UniformDouble() * (tops - 1));
    int base = -1;
    for (int t = 0; t < tops; ++t) {
      if (top[t] == target) continue;
      if (k-- == 0) base = top[t];
    }
    tar = {pos(base)[0], pos(base)[1], pos(base)[2] + kStackHeight};
  } else {
    tar = {rng().Uniform(kCubeXyLo[0], kCubeXyHi[0]), rng().Uniform(kCubeXyLo[1], kCubeXyHi[1]),
           0.02};
  }
  const double yaw = rng().Uniform(0, 2 * M_PI);
  for (int i = 0; i < cubes_; ++i) {
    if (i == target) {
      SetTarget(i, tar, yaw);
    } else {
      SetTarget(i, {0, 0, -0.3}, 0);  // out of the way, as OGBench's non-target markers
    }
  }
  info->target = ManipTarget::kCube;
  info->target_cube = target;
  info->target_cube_pos = tar;
  // OGBench's info: the yaw read back from the marker's quaternion, in (-pi, pi].
  info->target_cube_yaw = QuatYaw(data()->mocap_quat + 4 * mocap_[target]);
}

void CubeEnv::WriteObjectObs(float* obs) const {
  for (int i = 0; i < cubes_; ++i) {
    const double* q = data()->qpos + layout().CubeQpos(i);
    float* o = obs + 9 * i;
    for (int k = 0; k < 3; ++k) o[k] = static_cast<float>((q[k] - kObsCenter[k]) * kObsPosScale);
    for (int k = 0; k < 4; ++k) o[3 + k] = static_cast<float>(q[3 + k]);
    const double yaw = QuatYaw(q + 3);
    o[7] = static_cast<float>(std::cos(yaw));
    o[8] = static_cast<float>(std::sin(yaw));
  }
}

void CubeEnv::FillObjectInfo(ManipInfo* info) const {
  info->cubes = cubes_;
  for (int i = 0; i < cubes_; ++i) {
    const double* q = data()->qpos + layout().CubeQpos(i);
    info->cube_pos[i] = {q[0], q[1], q[2]};
    info->cube_quat[i] = {q[3], q[4], q[5], q[6]};
    const double yaw = QuatYaw(q + 3);
    info->cube_yaw[i] = yaw < 0 ? yaw + 2 * M_PI : yaw;  // [0, 2 pi), OGBench's get_yaw
  }
}

}  // namespace dfc::actor
