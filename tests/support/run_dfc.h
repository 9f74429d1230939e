// RunDfc: the dfc binary run as a user runs it, for the CLI tests: `DFC_BINARY args` through the
// shell, stdout captured (JSON output, printed paths) and stderr kept apart (progress, messages).
// `env_prefix` goes before the binary (e.g. "env -u CYCLONEDDS_URI").
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace dfc::testing {

struct CommandResult {
  int exit_code = -1;
  std::string stdout_text;
  std::string output;  // stderr
};

inline CommandResult RunCommand(const std::string& binary, const std::string& args,
                                const std::string& env_prefix = "") {
  CommandResult run;
  char err_path[] = "/tmp/dfc_cli_stderr_XXXXXX";
  const int fd = mkstemp(err_path);
  if (fd < 0) return run;
  close(fd);
  const std::string command =
      (env_prefix.empty() ? "" : env_prefix + " ") + binary + " " + args + " 2>" + err_path;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.stdout_text.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_path);
  run.output.assign(std::istreambuf_iterator<char>(err), std::istreambuf_iterator<char>());
  std::remove(err_path);
  return run;
}

}  // namespace dfc::testing
