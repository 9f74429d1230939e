// `dfc plot trajectories` and `dfc plot curves`: figures as PNG or SVG (by the --out extension).
//
//   dfc plot trajectories FILE --env NAME [--episodes N] [--out PATH]
//       the first N episodes of an OGBench-layout npz (`dfc eval --trajectories`, `dfc dataset
//       generate`) drawn over the env's maze (actor/maze_figure.h); default PATH: FILE as .png
//   dfc plot curves RUN_DIR [--out PATH] [--online-start STEP]
//       a run's learning curves (deploy/cli/curve_figures.h): from eval.csv, the success rate to
//       PATH and the return to PATH-return.EXT; from metrics.csv, every logged metric to
//       PATH-metrics.EXT; default PATH: RUN_DIR/curves.png
//
// Each prints the paths it wrote, one per line. Exit codes as for every dfc command: 0 written,
// 1 a file that cannot be read or written (the message names it, or the missing column), 2 a
// usage error (an --out extension other than .png / .svg, an unknown env).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddPlotCommands(CLI::App& app);

}  // namespace dfc::deploy
