#include "common/tasks/task_table.h"

#include <cstdio>
#include <vector>

namespace dfc::tasks {
namespace {

constexpr Capability kAll[] = {Capability::kLoad, Capability::kSimulate, Capability::kGenerate};

// What dfc can do with a row, e.g. "load, simulate, generate".
std::string Abilities(const TaskKind& kind) {
  std::string out;
  for (Capability c : kAll) {
    if (!kind.Can(c)) continue;
    if (!out.empty()) out += ", ";
    out += c == Capability::kLoad ? "load" : c == Capability::kSimulate ? "simulate" : "generate";
  }
  return out;
}

// The facts of a row, from its example (every name of a row shares them but the episode length
// of D4RL's umaze and the manipulation rows' per-scene dims and lengths, which the table states).
TaskInfo Example(const TaskKind& kind) { return *FindTask(kind.example); }

// The manipulation scenes of the example's row: a row holds one family (cube, scene, puzzle).
std::vector<const ManipLayout*> RowScenes(const TaskInfo& info) {
  std::vector<const ManipLayout*> scenes;
  for (const ManipLayout& l : ManipLayouts()) {
    if (l.family == info.manip->family) scenes.push_back(&l);
  }
  return scenes;
}

// "28, 37, 46, 55": one value per scene of a manipulation row, in the pattern's order; one value
// when they all agree.
std::string PerScene(const TaskInfo& info, int ManipLayout::*field) {
  std::string out;
  bool same = true;
  const std::vector<const ManipLayout*> scenes = RowScenes(info);
  for (const ManipLayout* l : scenes) {
    same = same && l->*field == scenes.front()->*field;
    out += (out.empty() ? "" : ", ") + std::to_string(l->*field);
  }
  return same ? std::to_string(scenes.front()->*field) : out;
}

std::string Dims(const TaskInfo& info) {
  const std::string obs =
      info.manip ? PerScene(info, &ManipLayout::obs_dim) : std::to_string(info.obs_dim);
  return obs + " / " + std::to_string(info.action_dim);
}

std::string Steps(const TaskInfo& info) {
  if (info.manip) return PerScene(info, &ManipLayout::max_episode_steps);
  return info.family == Family::kD4rlAntmaze ? "700 (umaze), 1000"
                                             : std::to_string(info.max_episode_steps);
}

// What one subtask of a manipulation family asks.
std::string ManipRuleText(const ManipLayout& layout) {
  char b[200];
  switch (layout.family) {
    case ManipFamily::kCube:
      std::snprintf(b, sizeof(b), "each cube within %.2f (3-D) of its goal", kCubeSuccessThreshold);
      break;
    case ManipFamily::kScene:
      std::snprintf(b, sizeof(b),
                    "the cube within %.2f (3-D) of its goal, each button's state equal to its "
                    "goal, the drawer and the window within %.2f of theirs",
                    kCubeSuccessThreshold, kSlideSuccessThreshold);
      break;
    case ManipFamily::kPuzzle:
      std::snprintf(b, sizeof(b), "each button's state equal to the task's goal");
      break;
  }
  return std::string(b) + ": r = satisfied subtasks - subtasks, mask = 1 - all satisfied";
}

}  // namespace

std::string Verb(Capability c, bool base) {
  switch (c) {
    case Capability::kLoad:
      return base ? "load data for" : "loads data for";
    case Capability::kSimulate:
      return base ? "simulate" : "simulates";
    case Capability::kGenerate:
      return base ? "generate data for" : "generates data for";
  }
  return "";
}

std::string RelabelText(const TaskInfo& info) {
  if (info.manip_success) return ManipRuleText(*info.manip);
  if (info.success) {
    char b[160];
    std::snprintf(b, sizeof(b),
                  "xy within %.1f of the task's goal: r = success - 1, mask = 1 - success",
                  info.success->threshold);
    return b;
  }
  switch (info.family) {
    case Family::kOgbenchMaze:
      return "none: rewards and masks as stored";
    case Family::kD4rlAntmaze:
      return "none: D4RL's r - 1, mask = 1 - terminal";
    case Family::kD4rl:
      return "none: rewards as stored, mask = 1 - terminal";
    case Family::kOgbenchManip:  // every manipulation name has its rule (manip_success)
      return "none: rewards and masks as stored";
  }
  return "";
}

std::string TaskList(std::optional<Capability> only) {
  std::string out;
  for (const TaskKind& kind : TaskKinds()) {
    if (only && !kind.Can(*only)) continue;
    out += "\n  " + kind.example;
    if (kind.pattern != kind.example) out += " (" + kind.pattern + ")";
    out += ": " + kind.what;
    if (!only) out += " [" + Abilities(kind) + "]";
  }
  return out;
}

std::string TaskNamesHelp(Capability c) {
  std::vector<std::string> names;
  for (const TaskKind& kind : TaskKinds()) {
    if (kind.Can(c)) names.push_back(kind.example);
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out + " (`dfc tasks` lists every name)";
}

std::string TaskTableText() {
  std::string out;
  for (const TaskKind& kind : TaskKinds()) {
    const TaskInfo info = Example(kind);
    out += kind.pattern + "\n";
    out += "  " + kind.what + "\n";
    out += "  dfc can: " + Abilities(kind) + "\n";
    out += "  obs / action dims " + Dims(info) + ", episode steps " + Steps(info) + "\n";
    out += "  relabel: " + RelabelText(info) + "\n";
    if (!kind.simulate) out += "  not simulated: " + kind.not_simulated + "\n";
    if (!kind.generate) out += "  not generated: " + kind.not_generated + "\n";
  }
  return out;
}

std::string TaskTableMarkdown() {
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  std::string out = std::string(kTableBegin) + "\n\n";
  out +=
      "| names | what | load data | simulate | generate data | obs / action | steps | relabel "
      "(success) rule |\n|---|---|---|---|---|---|---|---|\n";
  std::string reasons;
  for (const TaskKind& kind : TaskKinds()) {
    const TaskInfo info = Example(kind);
    out += "| `" + kind.pattern + "` | " + kind.what + " | " + yes(kind.load) + " | " +
           yes(kind.simulate) + " | " + yes(kind.generate) + " | " + Dims(info) + " | " +
           Steps(info) + " | " + RelabelText(info) + " |\n";
    if (!kind.simulate)
      reasons += "- `" + kind.pattern + "`, not simulated: " + kind.not_simulated + ".\n";
    if (!kind.generate)
      reasons += "- `" + kind.pattern + "`, not generated: " + kind.not_generated + ".\n";
  }
  return out + "\n" + reasons + "\n" + kTableEnd + "\n";
}

}  // namespace dfc::tasks
