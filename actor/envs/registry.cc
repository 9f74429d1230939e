#include "actor/envs/registry.h"

#include <map>
#include <mutex>

#include "actor/envs/maze_mjcf.h"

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

StatusOr<std::unique_ptr<Env>> MakeEnv(const std::string& name) {
  DFC_ASSIGN_OR_RETURN(auto env, MakeMazeEnv(name));
  return std::unique_ptr<Env>(std::move(env));
}

std::vector<std::string> EnvNames() { return MazeEnvNames(); }

}  // namespace dfc::actor
