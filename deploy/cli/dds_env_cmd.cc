#include "deploy/cli/dds_env_cmd.h"

#include <iostream>
#include <memory>

#include "deploy/cli/command.h"
#include "deploy/cli/dds_flags.h"

namespace dfc::deploy {

void AddDdsEnvCommand(CLI::App& app) {
  auto f = std::make_shared<DdsFlags>();
  CLI::App* cmd = app.add_subcommand(
      "dds-env",
      "Print the CYCLONEDDS_URI export (and the -i domain) that lets Cyclone's tools (cyclonedds "
      "ps/ls/subscribe, ddsperf) join the run on --domain / --tag");
  AddDdsFlags(*cmd, *f);
  OnRun(cmd, [f] {
    auto recipe = ToolRecipe(*f);
    if (!recipe.ok()) return Fail("dds-env", recipe.status().message(), 2);
    std::cout << *recipe;
    return 0;
  });
}

}  // namespace dfc::deploy
