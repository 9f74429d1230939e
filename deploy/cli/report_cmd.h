// `dfc report RUN_DIR [--out DIR] [--state x,y]... [--episodes N]`: a Markdown report of a run
// (of `dfc launch` or `dfc train`) a user can read and publish, written to RUN_DIR/report/ by
// default:
//   report.md           what ran (env, agent, config), the evaluations (before and after online
//                       fine-tuning), throughput, and the figures below
//   success.png         evaluation success against steps, the offline -> online switch marked
//   return.png          evaluation return against steps
//   metrics.png         every training metric against steps
//   trajectories.png    evaluation episodes of the final policy over the maze
//   returns-<k>.png     the return distribution at chosen states (default: the task's start and
//                       a point halfway to the goal) for the policy's action, from each critic
//                       (DFC: main critic quantiles and flow critic samples; FQL: its mean)
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddReportCommand(CLI::App& app);

}  // namespace dfc::deploy
