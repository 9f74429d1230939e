// `dfc bench dds --cases fanout` as a user runs it, at 1 and 3 reader processes: one JSON line per
// reader count and variant with the documented fields; nothing lost (every round complete, every
// Write OK, the SIGSTOPped reader catches up once resumed). And `dfc launch --dds-multicast`
// without a config is refused before anything starts. No timing assertions.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::testing::CommandResult;

CommandResult RunDfc(const std::string& args) { return dfc::testing::RunCommand(DFC_BINARY, args); }

TEST(BenchFanoutCliTest, PrintsEveryCountAndVariantWithNothingLost) {
  const CommandResult run =
      RunDfc("bench dds --json --cases fanout --fanout-counts 1,3 --fanout-rounds 3");
  ASSERT_EQ(run.exit_code, 0) << run.output << run.stdout_text;
  std::set<std::pair<int, std::string>> seen;
  std::istringstream in(run.stdout_text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line);
    ASSERT_EQ(j.at("case"), "fanout") << line;
    seen.emplace(j.at("readers").get<int>(), j.at("variant").get<std::string>());
    EXPECT_EQ(j.at("rounds"), 3) << line;
    EXPECT_EQ(j.at("bytes"), 811528 * 4) << line;  // the paper-size policy
    EXPECT_EQ(j.at("incomplete"), 0) << line;
    EXPECT_EQ(j.at("write_errors"), 0) << line;
    for (const char* key :
         {"write_median_ms", "write_p90_ms", "write_cpu_median_ms", "to_last_median_ms",
          "to_last_p90_ms", "write_vs_first", "to_last_vs_first"}) {
      ASSERT_TRUE(j.at(key).is_number()) << key << " in " << line;
      EXPECT_GT(j.at(key).get<double>(), 0.0) << key << " in " << line;
    }
    if (j.at("variant") == "stopped") EXPECT_EQ(j.at("resumed_reader_caught_up"), true) << line;
  }
  const std::set<std::pair<int, std::string>> want = {
      {1, "healthy"}, {3, "healthy"}, {3, "not_taking"}, {3, "stopped"}};
  EXPECT_EQ(seen, want) << run.stdout_text;
}

TEST(BenchFanoutCliTest, LaunchRefusesMulticastWithoutAConfig) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const CommandResult run = dfc::testing::RunCommand(
      DFC_BINARY, "launch --dds-multicast --env pointmaze-tworoute-v0 --out " + out,
      "env -u CYCLONEDDS_URI");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--dds-config"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out)) << "launch started before refusing";
}

}  // namespace
