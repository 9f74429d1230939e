// OGBench's goal-conditioned dataset names and the one rule about them that `dfc eval`, `dfc
// train` and `dfc launch` share. OGBench evaluates {pointmaze,antmaze}-*-{navigate,stitch}-v0 and
// the manipulation datasets' names ({cube-*,scene,puzzle-*}-{play,noisy}-v0), all without
// `singletask`, goal-conditioned: five evaluation goals given to the agent as input. dfc's agents
// (FQL, DFC, SAC) are not goal-conditioned, and FindTask reads such a name as its task1 (a
// manipulation name: its family's default task) with singletask semantics, so a number measured
// under it would be reported under OGBench's goal-conditioned name without being OGBench's
// goal-conditioned protocol. The names stay valid where they name data: `dfc dataset generate`,
// `dataset info`, the loaders.
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::tasks {

// True for OGBench's goal-conditioned names: {pointmaze,antmaze}-MAZE-{navigate,stitch}-v0 and
// SCENE-{play,noisy}-v0 (task_registry.h's goal_conditioned).
bool IsGoalConditionedName(const std::string& name);

// The five singletask tasks of a goal-conditioned name (MAZE-KIND-singletask-task1..5-v0); empty
// for any other name.
std::vector<std::string> SingletaskVariants(const std::string& name);

// OK for every name but a goal-conditioned one; for that, an error that says why `command`
// (e.g. "eval") does not train or evaluate under it and names the five singletask variants.
Status RefuseGoalConditioned(const std::string& name, const std::string& command);

}  // namespace dfc::tasks
