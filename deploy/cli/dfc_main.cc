// dfc: the user-facing front end. One binary, one subcommand per job; every command has --help.
//
// Exit codes: 0 success, 1 a runtime failure (the message says what and how to fix it), 2 a usage
// error (unknown command or option, bad value).
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "common/nn/isa.h"
#include "deploy/bench/bench_dds.h"
#include "deploy/bench/bench_env.h"
#include "deploy/bench/bench_nn.h"
#include "deploy/bench/bench_replay.h"
#include "deploy/bench/bench_step.h"
#include "deploy/cli/dataset_cmd.h"
#include "deploy/cli/dds_env_cmd.h"
#include "deploy/cli/eval_cmd.h"
#include "deploy/cli/export_policy_cmd.h"
#include "deploy/cli/inspect_cmd.h"
#include "deploy/cli/launch_cmd.h"
#include "deploy/cli/monitor_cmd.h"
#include "deploy/cli/plot_cmd.h"
#include "deploy/cli/report_cmd.h"
#include "deploy/cli/role_cmds.h"
#include "deploy/cli/security_cmd.h"
#include "deploy/cli/selftest_cmd.h"
#include "deploy/cli/tasks_cmd.h"
#include "deploy/cli/trace_cmd.h"
#include "deploy/cli/train_cmd.h"

int main(int argc, char** argv) {
  // A kernel set this CPU lacks (or a misspelt one) is refused before any command runs.
  if (const std::string bad = dfc::nn::CheckKernelsEnvironment(); !bad.empty()) {
    std::cerr << "dfc: " << bad << "\n";
    return 2;
  }
  CLI::App app{
      "dfc: Distributional Flow Critic — offline and offline-to-online RL with flow policies,\n"
      "trained by a distributed actor-learner over Cyclone DDS.",
      "dfc"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "dfc 0.1.0");

  CLI::App* bench = app.add_subcommand("bench", "Benchmarks, reported against this machine's peak");
  bench->require_subcommand(1);
  dfc::deploy::AddBenchDdsCommand(*bench);
  dfc::deploy::AddBenchEnvCommand(*bench);
  dfc::deploy::AddBenchNnCommand(*bench);
  dfc::deploy::AddBenchReplayCommand(*bench);
  dfc::deploy::AddBenchStepCommand(*bench);
  dfc::deploy::AddDatasetCommands(app);
  dfc::deploy::AddTrainCommand(app);
  dfc::deploy::AddInspectCommand(app);
  dfc::deploy::AddTraceCommand(app);
  dfc::deploy::AddEvalCommand(app);
  dfc::deploy::AddExportPolicyCommand(app);
  dfc::deploy::AddRoleCommands(app);
  dfc::deploy::AddLaunchCommand(app);
  dfc::deploy::AddReportCommand(app);
  dfc::deploy::AddMonitorCommand(app);
  dfc::deploy::AddDdsEnvCommand(app);
  dfc::deploy::AddSecurityCommands(app);
  dfc::deploy::AddPlotCommands(app);
  dfc::deploy::AddSelftestCommands(app);
  dfc::deploy::AddTasksCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& done) {
    return done.get_exit_code();  // a command's callback finished with this exit code
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  return 0;
}
