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
  StatusOr<SharedModel> model = CompileMjcf(PointMazeMjcf(map), "pointmaze-" + map.name);
  if (!model.ok()) return model.status();
  cache.emplace(map.name, *model);
  return *model;
}

StatusOr<std::unique_ptr<PointMazeEnv>> MakeMazeEnv(const std::string& name,
                                                    MazeEnvOptions options) {
  StatusOr<MazeSpec> spec = FindMazeSpec(name);
  if (!spec.ok()) return spec.status();
  StatusOr<SharedModel> model = MazeModel(*spec->map);
  if (!model.ok()) return model.status();
  return std::make_unique<PointMazeEnv>(std::move(spec).value(), *model, options);
}

StatusOr<std::unique_ptr<Env>> MakeEnv(const std::string& name) {
  StatusOr<std::unique_ptr<PointMazeEnv>> env = MakeMazeEnv(name);
  if (!env.ok()) return env.status();
  return std::unique_ptr<Env>(std::move(env).value());
}

std::vector<std::string> EnvNames() { return MazeEnvNames(); }

}  // namespace dfc::actor
