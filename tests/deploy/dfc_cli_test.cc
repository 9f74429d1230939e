// The dfc binary as a user runs it: --help on every command, exit codes, and `dfc bench nn --json`
// printing one well-formed object per line with the documented fields.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

namespace {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CommandResult RunDfc(const std::string& args) {
  CommandResult run;
  const std::string command = std::string(DFC_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.output.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

TEST(DfcCliTest, HelpOnEveryCommand) {
  for (const char* args : {"--help", "bench --help", "bench nn --help"}) {
    const CommandResult run = RunDfc(args);
    EXPECT_EQ(run.exit_code, 0) << args << "\n" << run.output;
    EXPECT_NE(run.output.find("Usage: dfc"), std::string::npos) << args;
  }
  EXPECT_NE(RunDfc("--help").output.find("bench"), std::string::npos);
  EXPECT_NE(RunDfc("bench nn --help").output.find("--json"), std::string::npos);
}

TEST(DfcCliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(RunDfc("").exit_code, 2);
  EXPECT_EQ(RunDfc("no-such-command").exit_code, 2);
  EXPECT_EQ(RunDfc("bench nn --threads 0").exit_code, 2);
  EXPECT_EQ(RunDfc("bench nn --no-such-flag").exit_code, 2);
}

TEST(DfcCliTest, BenchNnJsonHasOneObjectPerLineWithDocumentedFields) {
  const CommandResult run =
      RunDfc("bench nn --json --threads 1 --rows 64,100 --repetitions 1 --min-seconds 0");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::istringstream lines(run.output);
  std::string line;
  std::set<std::string> cases;
  std::set<int> rows;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);  // throws (fails the test) on a malformed line
    const std::string name = j.at("case");
    cases.insert(name);
    EXPECT_GT(j.at("gflops").get<double>(), 0.0) << line;
    EXPECT_EQ(j.at("threads").get<int>(), 1) << line;
    if (name == "fma_peak") continue;
    EXPECT_GT(j.at("seconds").get<double>(), 0.0) << line;
    rows.insert(j.at("rows").get<int>());
  }
  EXPECT_EQ(cases, (std::set<std::string>{"fma_peak", "gemm_512", "gemm_512_eigen", "mlp_fwd",
                                          "mlp_fwd_bwd", "actor_fwd_1row"}));
  EXPECT_EQ(rows, (std::set<int>{1, 64, 100}));
}

}  // namespace
