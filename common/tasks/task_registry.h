// The one task registry: every task name dfc knows, and for each what dfc can do with it (load
// its data, simulate it, generate its data), its dimensions and episode length, the dataset
// conventions of its family and the relabel (success) rule its data gets (docs/datasets.md,
// "Format conventions"; docs/tasks.md, "The tasks", whose table `dfc tasks --markdown` prints from
// TaskKinds()). Loaders use it to check a file against the env a user names (`--env`) and to
// relabel; the environments (actor/envs) and the data generators take their maze, task and kind
// from FindTask rather than parsing names themselves; every "unknown env" / "does not simulate"
// message and --env help text is made from the same rows (task_table.h).
//
// Thread-safety: immutable data built on first use (a function-local static); pure functions.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::tasks {

enum class Family {
  kOgbenchMaze,   // rewards/masks relabelled from qpos: r = success - 1, mask = 1 - success
  kD4rlAntmaze,   // D4RL antmaze: r - 1, mask = 1 - terminal
  kD4rl,          // other D4RL, and online tasks: rewards as stored, mask = 1 - terminal
  kOgbenchManip,  // OGBench cube / scene / puzzle: r = satisfied - subtasks, mask = 1 - all
};

// The relabel (success) rule a task's data gets when loaded; a task without one keeps its stored
// rewards (after its family's shift).
enum class Relabel {
  kNone,           // rewards as stored (D4RL's antmaze: r - 1), masks from the terminals
  kMazeXySuccess,  // OGBench's: success = the xy within the threshold of the goal (MazeSuccessRule)
  kManipSubtasks,  // OGBench's manipulation: r = satisfied subtasks - subtasks (ManipSuccessRule)
};

// What dfc can do with a task's name.
enum class Capability {
  kLoad,      // load and check a dataset file of it (`--dataset` with `--env`)
  kSimulate,  // step it in MuJoCo (eval, actors, online training)
  kGenerate,  // collect a dataset of it (`dfc dataset generate`, launch's default dataset)
};

// Who the simulator moves.
enum class Body { kPoint, kAnt, kArm /* the UR5e with the Robotiq 2F-85 (manipulation) */ };

// The dataset a simulated task's collector produces by default.
enum class DataKind {
  kNavigate,  // OGBench navigate
  kStitch,    // OGBench stitch
  kTask,      // ours: start -> goal of the one task
  kD4rl,      // D4RL antmaze's procedure (play or diverse as the name says; umaze: its own)
  kPlay,      // OGBench manipulation play: the plan oracle
  kNoisy,     // OGBench manipulation noisy: the Markov oracle
  kNone,      // no dataset (online only)
};

// Maze success: the xy at qpos[xy_offset], qpos[xy_offset + 1] within `threshold` of `goal`.
struct MazeSuccessRule {
  std::array<double, 2> goal = {0, 0};
  double threshold = 0;
  int xy_offset = 0;
  bool Success(const float* qpos) const;
};

// One row of the registry: a family of names that share their facts.
struct TaskKind {
  std::string pattern;  // the names, in brace notation: pointmaze-{medium,large}-...-v0
  std::string example;  // one concrete name (tests walk it; messages quote it)
  std::string what;     // one line for tables and messages
  bool load = false;
  bool simulate = false;
  bool generate = false;
  Relabel relabel = Relabel::kNone;
  // Why dfc does not simulate / generate it, and what to use instead (empty where it does).
  std::string not_simulated;
  std::string not_generated;

  bool Can(Capability c) const;
};

struct TaskInfo {
  std::string name;
  const TaskKind* kind = nullptr;  // its registry row (static storage)
  Family family = Family::kD4rl;
  Body body = Body::kAnt;
  std::string maze;  // a layout of maze_maps.h; empty for the open floor (ant-xy-v0) and the arm
  // The manipulation scene (manip_tasks.h, static storage); null for every other family.
  const ManipLayout* manip = nullptr;
  // OGBench's evaluation task 1..5. A name without one: 1 for the mazes, the family's default for
  // manipulation (cube 2, scene 2, puzzle 4), as OGBench.
  int task = 1;
  DataKind data_kind = DataKind::kNone;
  // OGBench's maze and manipulation dataset names without -singletask, which OGBench evaluates
  // goal-conditioned (goal_conditioned.h).
  bool goal_conditioned = false;
  // The name of the dataset the task's data comes from: a singletask name's dataset
  // (antmaze-large-navigate-singletask-task3-v0: antmaze-large-navigate-v0;
  // cube-double-play-singletask-task1-v0: cube-double-play-v0), else the name.
  std::string dataset_name;
  int obs_dim = 0;
  int action_dim = 0;
  int qpos_dim = 0;
  int qvel_dim = 0;
  int max_episode_steps = 0;
  std::optional<MazeSuccessRule> success;  // set exactly when kind->relabel == kMazeXySuccess
  // Set exactly when kind->relabel == kManipSubtasks: the rule of `task` in `manip`. Like the
  // mazes', a goal-conditioned name carries its default task's rule too (for loading its data;
  // training and evaluating under it are refused, goal_conditioned.h).
  std::optional<ManipSuccessRule> manip_success;
};

// Every row, in the order docs/tasks.md lists them.
const std::vector<TaskKind>& TaskKinds();

// The task called `name`, or an error naming it and listing every known row.
StatusOr<TaskInfo> FindTask(const std::string& name);

// The task called `name` when dfc can do `c` with it; otherwise an error that names it, says why
// dfc cannot (and what to use instead) and lists the rows that can.
StatusOr<TaskInfo> FindTaskFor(const std::string& name, Capability c);

}  // namespace dfc::tasks
