// `dfc tasks`: the task registry (common/tasks/task_registry.h): every name dfc knows, whether it
// loads its data, simulates it and generates its data, and the relabel rule its data gets.
// `--markdown` prints the table docs/tasks.md carries (a test keeps the page equal to it).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddTasksCommand(CLI::App& app);

}  // namespace dfc::deploy
