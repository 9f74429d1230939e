#include "deploy/cli/dds_env_cmd.h"

#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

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
  auto role = std::make_shared<std::string>("monitor");
  cmd->add_option("--as", *role,
                  "with --security: the role whose identity the tools take (monitor reads every "
                  "topic and writes none)")
      ->capture_default_str();
  OnRun(cmd, [f, role] {
    // Like every dfc command it takes CYCLONEDDS_URI as its config when --dds-config is not
    // given, so in a shell that sourced a recipe before, a second recipe stacks on the first.
    if (const char* env = std::getenv("CYCLONEDDS_URI");
        f->config.empty() && env != nullptr && *env != '\0') {
      std::cerr << "dds-env: note: building on this shell's CYCLONEDDS_URI (a recipe sourced "
                   "before?); run `unset CYCLONEDDS_URI` first for dfc's built-in config\n";
    }
    DFC_ASSIGN_OR_FAIL(const std::string recipe, ToolRecipe(*f, *role), "dds-env", 2);
    std::cout << recipe;
    return 0;
  });
}

}  // namespace dfc::deploy
