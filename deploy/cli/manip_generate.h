// The manipulation datasets (OGBench's cube / scene / puzzle play and noisy files) as `dfc dataset
// generate` and `dfc launch` collect them (actor/experts/manip_collector.h): the train file and
// OGBench's `-val` file (another tenth of the episodes, `X.npz` -> `X-val.npz`), in OGBench's npz
// layout, with a header line and progress on stderr.
//
// Thread-safety: GenerateManipData is reentrant (it runs its own OpenMP team).
#pragma once

#include <cstdint>
#include <string>

#include "common/status.h"
#include "common/tasks/task_registry.h"

namespace dfc::deploy {

struct ManipGenerateOptions {
  std::string kind;       // play | noisy; empty: as the name says
  int episodes = 0;       // train episodes; 0: OGBench's (1000, cube-triple 3000, quadruple 5000)
  int episode_steps = 0;  // 0: 1001
  std::uint64_t seed = 0;
  int threads = 0;  // 0: the usable cores
  bool val = true;  // also write the -val file (episodes / 10 of them, when that is >= 1)
};

// `X.npz` -> `X-val.npz` (OGBench's save_path.replace('.npz', '-val.npz')).
std::string ValPath(const std::string& out);

// Collects `task`'s dataset (its dataset_name's: a singletask name gets its play file) into
// `out` (and ValPath(out)); `verb` starts the header line.
Status GenerateManipData(const tasks::TaskInfo& task, const ManipGenerateOptions& options,
                         const std::string& out, const std::string& verb);

}  // namespace dfc::deploy
