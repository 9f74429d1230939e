#include "actor/envs/registry.h"

#include <map>
#include <mutex>

#include "actor/envs/ant_mjcf.h"
#include "actor/envs/cube_env.h"
#include "actor/envs/manip_mjcf.h"
#include "actor/envs/manip_objects_mjcf.h"
#include "actor/envs/manip_robot_mjcf.h"
#include "actor/envs/maze_mjcf.h"
#include "actor/envs/puzzle_env.h"
#include "actor/envs/scene_env.h"
#include "common/tasks/task_registry.h"
#include "common/tasks/task_table.h"

namespace dfc::actor {

StatusOr<SharedModel> MazeModel(const tasks::MazeMap& map) {
  static std::mutex mutex;
  static std::map<std::string, SharedModel> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(map.name);
  if (it != cache.end()) return it->second;
  DFC_ASSIGN_OR_RETURN(auto model, CompileMjcf(PointMazeMjcf(map), "pointmaze-" + map.name));
  cache.emplace(map.name, model);
  return model;
}

StatusOr<std::unique_ptr<PointMazeEnv>> MakeMazeEnv(const std::string& name,
                                                    MazeEnvOptions options) {
  DFC_ASSIGN_OR_RETURN(auto spec, FindMazeSpec(name));
  DFC_ASSIGN_OR_RETURN(auto model, MazeModel(*spec.map));
  return std::make_unique<PointMazeEnv>(std::move(spec), model, options);
}

StatusOr<SharedModel> AntMazeModel(const tasks::MazeMap& map) {
  static std::mutex mutex;
  static std::map<std::string, SharedModel> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(map.name);
  if (it != cache.end()) return it->second;
  DFC_ASSIGN_OR_RETURN(auto model, CompileMjcf(AntMjcf(&map), "antmaze-" + map.name));
  cache.emplace(map.name, model);
  return model;
}

StatusOr<std::unique_ptr<AntMazeEnv>> MakeAntMazeEnv(const std::string& name,
                                                     AntEnvOptions options) {
  DFC_ASSIGN_OR_RETURN(auto spec, FindAntMazeSpec(name));
  DFC_ASSIGN_OR_RETURN(auto model, AntMazeModel(*spec.map));
  return std::make_unique<AntMazeEnv>(std::move(spec), model, options);
}

StatusOr<SharedModel> OpenFloorAntModel() {
  static std::mutex mutex;
  static SharedModel cached;
  std::lock_guard<std::mutex> lock(mutex);
  if (cached) return cached;
  DFC_ASSIGN_OR_RETURN(cached, CompileMjcf(AntMjcf(nullptr), "ant"));
  return cached;
}

StatusOr<SharedModel> ManipModel(const tasks::ManipLayout& layout) {
  static std::mutex mutex;
  static std::map<std::string, SharedModel> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(layout.scene);
  if (it != cache.end()) return it->second;
  DFC_ASSIGN_OR_RETURN(auto model, CompileMjcf(ManipMjcf(layout, ManipObjectsMjcf(layout)),
                                               "manip-" + layout.scene));
  cache.emplace(layout.scene, model);
  return model;
}

StatusOr<SharedModel> ManipArmModel() {
  static std::mutex mutex;
  static SharedModel cached;
  std::lock_guard<std::mutex> lock(mutex);
  if (cached) return cached;
  DFC_ASSIGN_OR_RETURN(cached, CompileMjcf(Ur5eArmMjcf(), "ur5e-arm"));
  return cached;
}

StatusOr<std::unique_ptr<ManipEnv>> MakeManipEnvFor(const std::string& name,
                                                    const tasks::ManipLayout& layout, int task,
                                                    ManipEnvOptions options) {
  if (task < 1 || task > 5) {
    return Status::Error(name + ": manipulation tasks are numbered 1..5, not " +
                         std::to_string(task));
  }
  ManipEnvConfig config;
  config.name = name;
  config.layout = &layout;
  config.task = task;
  config.options = options;
  DFC_ASSIGN_OR_RETURN_CTX(config.model, ManipModel(layout), "env " + name);
  DFC_ASSIGN_OR_RETURN_CTX(config.arm_model, ManipArmModel(), "env " + name);
  switch (layout.family) {
    case tasks::ManipFamily::kCube:
      return std::unique_ptr<ManipEnv>(std::make_unique<CubeEnv>(std::move(config)));
    case tasks::ManipFamily::kScene:
      return std::unique_ptr<ManipEnv>(std::make_unique<SceneEnv>(std::move(config)));
    case tasks::ManipFamily::kPuzzle:
      return std::unique_ptr<ManipEnv>(std::make_unique<PuzzleEnv>(std::move(config)));
  }
  return Status::Error(name + ": unknown manipulation family");
}

StatusOr<std::unique_ptr<ManipEnv>> MakeManipEnv(const std::string& name, ManipEnvOptions options) {
  DFC_ASSIGN_OR_RETURN(const tasks::TaskInfo info,
                       tasks::FindTaskFor(name, tasks::Capability::kSimulate));
  if (info.body != tasks::Body::kArm || info.manip == nullptr) {
    return Status::Error(name + " is not a manipulation task; the tasks dfc simulates:" +
                         tasks::TaskList(tasks::Capability::kSimulate));
  }
  return MakeManipEnvFor(name, *info.manip, info.task, options);
}

StatusOr<std::unique_ptr<Env>> MakeEnv(const std::string& name) {
  DFC_ASSIGN_OR_RETURN(const tasks::TaskInfo info,
                       tasks::FindTaskFor(name, tasks::Capability::kSimulate));
  if (info.body == tasks::Body::kArm) {
    DFC_ASSIGN_OR_RETURN(auto env, MakeManipEnvFor(name, *info.manip, info.task));
    return std::unique_ptr<Env>(std::move(env));
  }
  if (info.body == tasks::Body::kAnt && info.maze.empty()) {
    DFC_ASSIGN_OR_RETURN(auto model, OpenFloorAntModel());
    return std::unique_ptr<Env>(std::make_unique<AntXyEnv>(model));
  }
  if (info.body == tasks::Body::kAnt) {
    DFC_ASSIGN_OR_RETURN(auto env, MakeAntMazeEnv(name));
    return std::unique_ptr<Env>(std::move(env));
  }
  DFC_ASSIGN_OR_RETURN(auto env, MakeMazeEnv(name));
  return std::unique_ptr<Env>(std::move(env));
}

StatusOr<SharedModel> EnvModel(const std::string& name) {
  DFC_ASSIGN_OR_RETURN(const tasks::TaskInfo info,
                       tasks::FindTaskFor(name, tasks::Capability::kSimulate));
  if (info.body == tasks::Body::kArm) return ManipModel(*info.manip);
  if (info.body == tasks::Body::kAnt && info.maze.empty()) return OpenFloorAntModel();
  if (info.body == tasks::Body::kAnt) {
    DFC_ASSIGN_OR_RETURN(auto spec, FindAntMazeSpec(name));
    return AntMazeModel(*spec.map);
  }
  DFC_ASSIGN_OR_RETURN(auto spec, FindMazeSpec(name));
  return MazeModel(*spec.map);
}

int EnvSubsteps(const std::string& name) {
  const StatusOr<tasks::TaskInfo> info = tasks::FindTask(name);
  if (info.ok() && info->body == tasks::Body::kArm) return kManipSubsteps;
  return info.ok() && info->body == tasks::Body::kAnt ? kAntFrameSkip : kPointSubsteps;
}

}  // namespace dfc::actor
