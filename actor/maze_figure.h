// MakeMazeFigure / AddTrajectories: a point maze drawn as a plot::Figure in world coordinates (the
// frame the env's observations use), so that trajectories from a dataset or an evaluation lie on
// it unchanged. The figure owns copies of everything it draws.
//
//   walls         filled squares, cell centre +- 2 (cell (i, j) has its centre at x = 4j - 4,
//                 y = 4i - 4; y grows with the row, so row 0 is at the bottom)
//   start         a black dot at the start cell's centre
//   goal          a gold disk of the success radius, outlined
//   teleporters   translucent purple disks of the trigger radius (inbound) and purple dots (exits)
//   risky cells   translucent orange squares
//
// The plot area is sized so that one world unit is as long in x as in y (an equal-aspect map)
// with a strip right of the maze that holds the legend, where it hides nothing.
//
// Call order: MakeMazeFigure, then AddTrajectories (any number of times; later ones paint over
// earlier ones), then Save / Render. Thread-safety: pure functions of their arguments.
#pragma once

#include <string>
#include <vector>

#include "actor/envs/maze_specs.h"
#include "common/plot/color.h"
#include "common/plot/figure.h"
#include "common/tasks/maze_maps.h"

namespace dfc::actor {

inline constexpr plot::Rgb kMazeWallColor{72, 79, 92};
inline constexpr plot::Rgb kMazeGoalColor{255, 196, 0};
inline constexpr plot::Rgb kMazeRiskyColor{230, 85, 13};
inline constexpr plot::Rgb kMazeTeleportColor{117, 70, 200};

struct MazeFigureOptions {
  int cell_px = 0;         // pixels per maze cell; 0: the longer side of the maze is ~640 px
  bool legend = true;      // start / goal / teleporter / risky entries in a strip on the right
  std::string title = "";  // default: the env name
};

// The maze of `spec` with its start, goal and special cells. spec.map must be set (a DFC_CHECK;
// FindMazeSpec always sets it).
plot::Figure MakeMazeFigure(const MazeSpec& spec, const MazeFigureOptions& options = {});

// One episode's path in world coordinates: xs[k], ys[k] is the point's position after k steps.
struct XyPath {
  std::vector<double> xs;
  std::vector<double> ys;
};

struct TrajectoryStyle {
  double width = 1.5;  // line width in px
  // Opacity of every line; 0: automatic, opaque for up to kOpaqueTrajectories paths and fading
  // as 1 / count beyond that (never below 0.15), so that dense data reads as density.
  float alpha = 0.0f;
  double end_radius = 3.5;  // px of the dot marking each path's last point
  // A step longer than this (world units) is a jump, not a walk (a teleporter): the line breaks
  // there and a thin dashed segment joins the two ends.
  double jump_length = tasks::kMazeUnit;
};

inline constexpr int kOpaqueTrajectories = 10;

// Draws each path as a polyline in PaletteColor(k) (k its index in `paths`) with a dot at its
// end. A non-finite point breaks its line; a path without a finite point draws nothing.
// xs and ys of each path have equal lengths (a DFC_CHECK).
void AddTrajectories(plot::Figure& figure, const std::vector<XyPath>& paths,
                     const TrajectoryStyle& style = {});

// The opacity AddTrajectories uses for `count` paths under `style`.
float TrajectoryAlpha(const TrajectoryStyle& style, int count);

}  // namespace dfc::actor
