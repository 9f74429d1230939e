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

#include "common/status.h"

namespace dfc::deploy {

// Prints "dfc <command>: <message>" on stderr; returns `code`.
inline int Fail(std::string_view command, const std::string& message, int code = 1) {
  std::cerr << "dfc " << command << ": " << message << std::endl;
  return code;
}

// Declares or assigns `lhs` from `expr` (a StatusOr<T>), or returns Fail(command, its message,
// code) from the enclosing command's Run (common/status.h's DFC_ASSIGN_OR_RETURN, for functions
// that return an exit code):
//   DFC_ASSIGN_OR_FAIL(auto env, actor::MakeEnv(name), kCommand, 2);
#define DFC_ASSIGN_OR_FAIL(lhs, expr, command, code) \
  DFC_ASSIGN_OR_FAIL_IMPL_(DFC_STATUS_CONCAT_(dfc_failor_, __LINE__), lhs, expr, command, code)
#define DFC_ASSIGN_OR_FAIL_IMPL_(tmp, lhs, expr, command, code)                       \
  auto tmp = (expr);                                                                  \
  if (!tmp.ok()) return ::dfc::deploy::Fail(command, tmp.status().message(), (code)); \
  lhs = std::move(tmp).value()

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
