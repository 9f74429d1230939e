// What every `dfc` command shares: its error line and its CLI11 wiring. A command's Run returns
// the process's exit code (0 done, 1 a failure of the world, 2 a wrong invocation or config);
// OnRun makes CLI11 exit with it.
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <string_view>
#include <utility>

namespace dfc::deploy {

// Prints "dfc <command>: <message>" on stderr; returns `code`.
inline int Fail(std::string_view command, const std::string& message, int code = 1) {
  std::cerr << "dfc " << command << ": " << message << std::endl;
  return code;
}

// Runs `run()` when `cmd` is the chosen command and exits with what it returns.
template <typename Run>
void OnRun(CLI::App* cmd, Run run) {
  cmd->callback([run = std::move(run)] { throw CLI::RuntimeError(run()); });
}

}  // namespace dfc::deploy
