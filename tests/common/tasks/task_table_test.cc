// The registry as text: docs/tasks.md carries exactly the table the registry prints (between its
// markers, the prose around it hand-written), and the messages name what they should.
#include "common/tasks/task_table.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace dfc::tasks {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(TaskTableTest, DocsTasksMdCarriesTheTableTheRegistryPrints) {
  const std::string page = ReadFile(std::string(DFC_SOURCE_DIR) + "/docs/tasks.md");
  const std::size_t begin = page.find(kTableBegin);
  ASSERT_NE(begin, std::string::npos) << "docs/tasks.md lost the table's opening marker";
  const std::size_t end = page.find(kTableEnd, begin);
  ASSERT_NE(end, std::string::npos) << "docs/tasks.md lost the table's closing marker";
  const std::string in_page = page.substr(begin, end + std::string(kTableEnd).size() + 1 - begin);
  EXPECT_EQ(in_page, TaskTableMarkdown())
      << "docs/tasks.md's task table differs from the registry: replace it (markers included) "
         "with the output of `dfc tasks --markdown`";
}

TEST(TaskTableTest, EveryRowIsInTheTableWithItsClaims) {
  const std::string md = TaskTableMarkdown();
  for (const TaskKind& kind : TaskKinds()) {
    const std::string row = "| `" + kind.pattern + "` | " + kind.what + " | " +
                            (kind.load ? "yes" : "no") + " | " + (kind.simulate ? "yes" : "no") +
                            " | " + (kind.generate ? "yes" : "no") + " |";
    EXPECT_NE(md.find(row), std::string::npos) << row << "\nin\n" << md;
    if (!kind.simulate) {
      EXPECT_NE(md.find(kind.not_simulated), std::string::npos) << kind.pattern;
    }
    if (!kind.generate) {
      EXPECT_NE(md.find(kind.not_generated), std::string::npos) << kind.pattern;
    }
  }
}

TEST(TaskTableTest, ListsHoldOnlyTheRowsWithTheCapability) {
  const std::string simulated = TaskList(Capability::kSimulate);
  EXPECT_NE(simulated.find("ant-xy-v0"), std::string::npos) << simulated;
  EXPECT_NE(simulated.find("antmaze-large-play-v2"), std::string::npos) << simulated;
  EXPECT_NE(simulated.find("antmaze-large-navigate-singletask-task1-v0"), std::string::npos);
  EXPECT_EQ(simulated.find("antmaze-teleport"), std::string::npos) << simulated;
  EXPECT_EQ(simulated.find("antmaze-umaze-v0"), std::string::npos) << simulated;
  const std::string generated = TaskNamesHelp(Capability::kGenerate);
  EXPECT_EQ(generated.find("ant-xy-v0"), std::string::npos) << generated;
  EXPECT_NE(generated.find("pointmaze-risky-v0"), std::string::npos) << generated;
  EXPECT_NE(generated.find("`dfc tasks`"), std::string::npos) << generated;
}

TEST(TaskTableTest, RelabelTextNamesTheRuleOfEachFamily) {
  EXPECT_EQ(RelabelText(*FindTask("pointmaze-tworoute-v0")),
            "xy within 1.0 of the task's goal: r = success - 1, mask = 1 - success");
  EXPECT_EQ(RelabelText(*FindTask("antmaze-giant-stitch-v0")),
            "xy within 0.5 of the task's goal: r = success - 1, mask = 1 - success");
  EXPECT_EQ(RelabelText(*FindTask("pointmaze-risky-v0")), "none: rewards and masks as stored");
  EXPECT_EQ(RelabelText(*FindTask("antmaze-umaze-v1")), "none: D4RL's r - 1, mask = 1 - terminal");
  EXPECT_EQ(RelabelText(*FindTask("ant-xy-v0")), "none: rewards as stored, mask = 1 - terminal");
}

}  // namespace
}  // namespace dfc::tasks
