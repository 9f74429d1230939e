// `dfc dataset generate`: a dataset of one of dfc's simulated tasks, collected by the task's
// expert (the point mazes' scripted one, actor/experts/maze_collector.h; the ant's walker,
// actor/experts/walker.h) in the datasets' own layouts, so the same loaders read ours and theirs.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "actor/envs/ant_maze_env.h"
#include "actor/policy_file.h"
#include "common/status.h"

namespace dfc::deploy {

void AddDatasetGenerateCommand(CLI::App& dataset);

// What an ant maze's collection may override; 0 / < 0 / empty keep the task's defaults.
struct AntGenerateOptions {
  std::string kind;  // OGBench names: navigate | stitch; empty: as the name says
  int episodes = 0;
  int episode_steps = 0;
  double noise = -1;
  std::uint64_t seed = 0;
  int threads = 0;  // 0: the usable cores
};

// Collects the ant maze's data with `walker` into `out`, with a header line (starting with
// `verb`) and progress on stderr: OGBench names as navigate / stitch npz (ant_maze_collector.h),
// D4RL names as play / diverse HDF5 (d4rl_ant_collector.h). `dfc dataset generate` and
// `dfc launch` both collect through it.
Status GenerateAntData(const actor::AntMazeSpec& spec, const actor::PolicyFile& walker,
                       const AntGenerateOptions& options, const std::string& out,
                       const std::string& verb);

}  // namespace dfc::deploy
