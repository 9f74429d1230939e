// What every `dfc` command shares: its error line, its CLI11 wiring, and the path of the running
// binary (the launcher and the benchmarks start their roles as processes of this same binary). A
// command's Run returns the process's exit code (0 done, 1 a failure of the world, 2 a wrong
// invocation or config); OnRun makes CLI11 exit with it.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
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

// The running binary (/proc/self/exe), or "dfc" (found on PATH) when it cannot be read. A binary
// rebuilt while it runs reads as "PATH (deleted)": the suffix is dropped, so children run the new
// file.
inline std::string SelfExe() {
  std::error_code ec;
  std::string p = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) return "dfc";
  const std::string deleted = " (deleted)";
  if (p.size() > deleted.size() && p.ends_with(deleted)) p.resize(p.size() - deleted.size());
  return p;
}

// Runs `run()` when `cmd` is the chosen command and exits with what it returns.
template <typename Run>
void OnRun(CLI::App* cmd, Run run) {
  cmd->callback([run = std::move(run)] { throw CLI::RuntimeError(run()); });
}

}  // namespace dfc::deploy
