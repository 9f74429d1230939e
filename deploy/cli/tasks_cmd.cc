#include "deploy/cli/tasks_cmd.h"

#include <iostream>
#include <memory>

#include "common/tasks/task_table.h"
#include "deploy/cli/command.h"

namespace dfc::deploy {

void AddTasksCommand(CLI::App& app) {
  auto markdown = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "tasks",
      "The tasks dfc knows: for each, whether dfc loads its data, simulates it and generates its "
      "data, its dims and episode length, and the relabel (success) rule of its data");
  cmd->add_flag("--markdown", *markdown,
                "The Markdown table of docs/tasks.md (\"The tasks\") instead of the text list");
  OnRun(cmd, [markdown] {
    std::cout << (*markdown ? tasks::TaskTableMarkdown() : tasks::TaskTableText());
    return 0;
  });
}

}  // namespace dfc::deploy
