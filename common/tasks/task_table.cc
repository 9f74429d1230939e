#include "common/tasks/task_table.h"

#include <cstdio>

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
// of D4RL's umaze, which the table states).
TaskInfo Example(const TaskKind& kind) { return *FindTask(kind.example); }

std::string Dims(const TaskInfo& info) {
  return std::to_string(info.obs_dim) + " / " + std::to_string(info.action_dim);
}

std::string Steps(const TaskInfo& info) {
  return info.family == Family::kD4rlAntmaze ? "700 (umaze), 1000"
                                             : std::to_string(info.max_episode_steps);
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
