#include "common/tasks/task_registry.h"

#include <cmath>
#include <optional>
#include <regex>

#include "common/tasks/maze_maps.h"
#include "common/tasks/task_table.h"

namespace dfc::tasks {
namespace {

// A row's name matcher and what a match says about the task. The regexes are the only parser of
// task names in dfc.
struct Parser {
  std::regex re;
  void (*fill)(const std::smatch& m, TaskInfo& info);
};

constexpr int kAntObs = 29, kAntActions = 8, kAntQpos = 15, kAntQvel = 14;
// The arm's action: [dx, dy, dz, dyaw, dgrip] in [-1, 1] (docs/tasks.md, "The manipulation tasks").
constexpr int kArmActions = 5;

void Point(TaskInfo& info, int max_episode_steps) {
  info.body = Body::kPoint;
  info.obs_dim = info.action_dim = info.qpos_dim = info.qvel_dim = 2;
  info.max_episode_steps = max_episode_steps;
}

void Ant(TaskInfo& info, int max_episode_steps) {
  info.body = Body::kAnt;
  info.obs_dim = kAntObs;
  info.action_dim = kAntActions;
  info.qpos_dim = kAntQpos;
  info.qvel_dim = kAntQvel;
  info.max_episode_steps = max_episode_steps;
}

// OGBench's singletask rule: the goal cell's centre of the task, within `threshold`.
void XySuccess(TaskInfo& info, double threshold) {
  MazeSuccessRule rule;
  rule.goal = CellCenter(FindMazeMap(info.maze)->tasks[info.task - 1].goal);
  rule.threshold = threshold;
  info.success = rule;
}

// OGBench locomaze names: m[1] maze, m[2] navigate|stitch, m[5] the task digit.
void OgbenchMaze(const std::smatch& m, TaskInfo& info) {
  info.family = Family::kOgbenchMaze;
  info.maze = m[1];
  info.task = m[5].matched ? std::stoi(m[5]) : 1;  // no task suffix = task1, as OGBench
  info.data_kind = m[2] == "stitch" ? DataKind::kStitch : DataKind::kNavigate;
  info.goal_conditioned = !m[3].matched;
  const std::string body = info.name.substr(0, info.name.find('-'));  // pointmaze | antmaze
  info.dataset_name = body + "-" + info.maze + "-" + m[2].str() + "-v0";
}

void OgbenchPointMaze(const std::smatch& m, TaskInfo& info) {
  OgbenchMaze(m, info);
  Point(info, 1000);
  XySuccess(info, 1.0);
}

void OgbenchAntMaze(const std::smatch& m, TaskInfo& info) {
  OgbenchMaze(m, info);
  Ant(info, 1000);
  XySuccess(info, 0.5);
}

// Our showcase mazes (actor/envs/maze_specs.cc): OGBench's point-maze conventions, 500 steps.
void OursMaze(const std::smatch& m, TaskInfo& info) {
  info.family = Family::kOgbenchMaze;
  info.maze = m[1];
  info.data_kind = DataKind::kTask;
  Point(info, 500);
  // risky's penalties are random, so its files store rewards and masks: no rule.
  if (m[1] == "tworoute") XySuccess(info, 1.0);
}

// D4RL antmaze names: m[1] umaze | umaze-diverse | medium-play | ..., m[2] the version digit.
void D4rlAntMaze(const std::smatch& m, TaskInfo& info) {
  const std::string layout = m[1];
  info.family = Family::kD4rlAntmaze;
  info.maze = layout.substr(0, layout.find('-'));  // umaze, medium, large
  info.data_kind = DataKind::kD4rl;
  Ant(info, info.maze == "umaze" ? 700 : 1000);
}

// OGBench's online-ant-xy (the walker's task): no dataset of its own; what its runs collect keeps
// its stored rewards.
void AntXy(const std::smatch&, TaskInfo& info) {
  info.family = Family::kD4rl;
  info.data_kind = DataKind::kNone;
  Ant(info, 1000);
}

// OGBench's manipulation names: m[1] the scene (manip_tasks.h), m[2] play | noisy, m[3] the
// singletask part, m[5] the task digit.
void OgbenchManip(const std::smatch& m, TaskInfo& info) {
  const ManipLayout* layout = FindManipLayout(m[1]);
  info.family = Family::kOgbenchManip;
  info.body = Body::kArm;
  info.manip = layout;
  info.task = m[5].matched ? std::stoi(m[5]) : layout->default_task;
  info.data_kind = m[2] == "noisy" ? DataKind::kNoisy : DataKind::kPlay;
  info.goal_conditioned = !m[3].matched;
  info.dataset_name = m[1].str() + "-" + m[2].str() + "-v0";
  info.obs_dim = layout->obs_dim;
  info.action_dim = kArmActions;
  info.qpos_dim = layout->qpos_dim;
  info.qvel_dim = layout->qvel_dim;
  info.max_episode_steps = layout->max_episode_steps;
  info.manip_success = ManipSuccessRule{layout, &ManipTaskOf(*layout, info.task)};
}

constexpr char kD4rlLayouts[] =
    "(umaze|umaze-diverse|medium-play|medium-diverse|large-play|large-diverse)";

struct Registry {
  std::vector<TaskKind> kinds;
  std::vector<Parser> parsers;  // parsers[i] reads the names of kinds[i]
};

const Registry& TheRegistry() {
  static const Registry registry = [] {
    Registry r;
    auto add = [&r](TaskKind kind, const std::string& re,
                    void (*fill)(const std::smatch&, TaskInfo&)) {
      r.kinds.push_back(std::move(kind));
      r.parsers.push_back({std::regex(re), fill});
    };
    const std::string singletask = R"((-singletask(-task([1-5]))?)?)";
    add({.pattern = "pointmaze-{medium,large,giant,teleport}-{navigate,stitch}"
                    "[-singletask[-task{1..5}]]-v0",
         .example = "pointmaze-medium-navigate-singletask-task1-v0",
         .what = "OGBench's point mazes; teleport with its teleporters",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kMazeXySuccess},
        "pointmaze-(medium|large|giant|teleport)-(navigate|stitch)" + singletask + "-v0",
        OgbenchPointMaze);
    add({.pattern = "pointmaze-tworoute-v0",
         .example = "pointmaze-tworoute-v0",
         .what = "ours: two equally short routes around a block (multimodal actions)",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kMazeXySuccess},
        "pointmaze-(tworoute)-v0", OursMaze);
    add({.pattern = "pointmaze-risky-v0",
         .example = "pointmaze-risky-v0",
         .what = "ours: a risky shortcut beside a safe detour (multimodal returns); files store "
                 "the random penalties",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kNone},
        "pointmaze-(risky)-v0", OursMaze);
    add({.pattern = "antmaze-{medium,large,giant}-{navigate,stitch}[-singletask[-task{1..5}]]-v0",
         .example = "antmaze-large-navigate-singletask-task1-v0",
         .what = "OGBench's ant mazes; data from the shipped walker steered by the BFS oracle",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kMazeXySuccess},
        "antmaze-(medium|large|giant)-(navigate|stitch)" + singletask + "-v0", OgbenchAntMaze);
    add({.pattern = "antmaze-teleport-{navigate,stitch}[-singletask[-task{1..5}]]-v0",
         .example = "antmaze-teleport-navigate-v0",
         .what = "OGBench's ant teleport maze: its published datasets",
         .load = true,
         .simulate = false,
         .generate = false,
         .relabel = Relabel::kMazeXySuccess,
         .not_simulated = "dfc's ant mazes have no teleporters (the point maze has them: "
                          "pointmaze-teleport-navigate-singletask-task1-v0)",
         .not_generated = "generating its data needs the ant teleport maze, which dfc does not "
                          "simulate; load OGBench's published file with --dataset"},
        "antmaze-(teleport)-(navigate|stitch)" + singletask + "-v0", OgbenchAntMaze);
    add({.pattern = "antmaze-{umaze,umaze-diverse,medium-play,medium-diverse,large-play,"
                    "large-diverse}-v2",
         .example = "antmaze-large-play-v2",
         .what = "D4RL's ant mazes; data by D4RL's procedure with the shipped walker (HDF5)",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kNone},
        std::string("antmaze-") + kD4rlLayouts + "-v2", D4rlAntMaze);
    add({.pattern = "antmaze-{umaze,umaze-diverse,medium-play,medium-diverse,large-play,"
                    "large-diverse}-v{0,1}",
         .example = "antmaze-umaze-v0",
         .what = "D4RL's older antmaze files",
         .load = true,
         .simulate = false,
         .generate = false,
         .relabel = Relabel::kNone,
         .not_simulated = "D4RL's v0 / v1 envs drew the goal once per process; dfc simulates "
                          "the v2 resets: use the same name with -v2 (same maze, same goal)",
         .not_generated = "dfc generates D4RL's v2 files: use the same name with -v2"},
        std::string("antmaze-") + kD4rlLayouts + "-v[01]", D4rlAntMaze);
    add({.pattern = "ant-xy-v0",
         .example = "ant-xy-v0",
         .what = "OGBench's online-ant-xy: the ant walks along a commanded direction (the "
                 "walker's task)",
         .load = true,
         .simulate = true,
         .generate = false,
         .relabel = Relabel::kNone,
         .not_generated = "it has no offline data (it is the walker's online task): give --agent "
                          "sac, or --offline-steps 0 to train online from scratch"},
        "ant-xy-v0", AntXy);
    const std::string manip_kinds = "-(play|noisy)" + singletask + "-v0";
    add({.pattern =
             "cube-{single,double,triple,quadruple}-{play,noisy}[-singletask[-task{1..5}]]-v0",
         .example = "cube-double-play-singletask-task1-v0",
         .what = "OGBench's cube pick-and-place with 1 to 4 cubes on a UR5e arm",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kManipSubtasks},
        "(cube-(?:single|double|triple|quadruple))" + manip_kinds, OgbenchManip);
    add({.pattern = "scene-{play,noisy}[-singletask[-task{1..5}]]-v0",
         .example = "scene-play-singletask-task2-v0",
         .what = "OGBench's scene: a cube, a drawer, a window and two lock buttons",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kManipSubtasks},
        "(scene)" + manip_kinds, OgbenchManip);
    add({.pattern = "puzzle-{3x3,4x4}-{play,noisy}[-singletask[-task{1..5}]]-v0",
         .example = "puzzle-3x3-play-singletask-task1-v0",
         .what = "OGBench's lights-out puzzle: a press toggles a button and its grid neighbours",
         .load = true,
         .simulate = true,
         .generate = true,
         .relabel = Relabel::kManipSubtasks},
        "(puzzle-(?:3x3|4x4))" + manip_kinds, OgbenchManip);
    return r;
  }();
  return registry;
}

}  // namespace

bool MazeSuccessRule::Success(const float* qpos) const {
  const double dx = qpos[xy_offset] - goal[0];
  const double dy = qpos[xy_offset + 1] - goal[1];
  return std::sqrt(dx * dx + dy * dy) <= threshold;
}

bool TaskKind::Can(Capability c) const {
  switch (c) {
    case Capability::kLoad:
      return load;
    case Capability::kSimulate:
      return simulate;
    case Capability::kGenerate:
      return generate;
  }
  return false;
}

const std::vector<TaskKind>& TaskKinds() { return TheRegistry().kinds; }

StatusOr<TaskInfo> FindTask(const std::string& name) {
  const Registry& r = TheRegistry();
  std::smatch m;
  for (std::size_t i = 0; i < r.kinds.size(); ++i) {
    if (!std::regex_match(name, m, r.parsers[i].re)) continue;
    TaskInfo info;
    info.name = name;
    info.dataset_name = name;
    info.kind = &r.kinds[i];
    r.parsers[i].fill(m, info);
    return info;
  }
  return Status::Error("unknown env '" + name + "'; the tasks dfc knows (`dfc tasks` prints " +
                       "what it can do with each):" + TaskList(std::nullopt));
}

StatusOr<TaskInfo> FindTaskFor(const std::string& name, Capability c) {
  StatusOr<TaskInfo> info = FindTask(name);
  const std::string list = "; the tasks dfc " + Verb(c) + ":" + TaskList(c);
  if (!info.ok()) return Status::Error("unknown env '" + name + "'" + list);
  if (info->kind->Can(c)) return info;
  const std::string& why =
      c == Capability::kSimulate ? info->kind->not_simulated : info->kind->not_generated;
  return Status::Error(name + " is a task dfc knows but does not " + Verb(c, /*base=*/true) +
                       (why.empty() ? std::string() : ": " + why) + list);
}

}  // namespace dfc::tasks
