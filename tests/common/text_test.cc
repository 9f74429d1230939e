// Tests common/text.{h,cc}: Trim, Split and Join, the one copy the config parser and the CSV and
// metrics-log readers share.
#include "common/text.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace dfc {
namespace {

TEST(TextTest, TrimDropsBlanksAtBothEndsOnly) {
  EXPECT_EQ(Trim("  a b\t\r\n"), "a b");
  EXPECT_EQ(Trim("x"), "x");
  EXPECT_EQ(Trim(" \t\r\n"), "");
  EXPECT_EQ(Trim(""), "");
}

TEST(TextTest, SplitKeepsEmptyPieces) {
  EXPECT_EQ(Split("a,,b", ','), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(Split("", ','), (std::vector<std::string>{""}));
  EXPECT_EQ(Split("a,", ','), (std::vector<std::string>{"a", ""}));
  EXPECT_EQ(Split("a.b", ','), (std::vector<std::string>{"a.b"}));
}

TEST(TextTest, JoinPutsTheSeparatorBetween) {
  EXPECT_EQ(Join({"a", "b", "c"}, ", "), "a, b, c");
  EXPECT_EQ(Join({"a"}, ", "), "a");
  EXPECT_EQ(Join({}, ", "), "");
  EXPECT_EQ(Join(Split("x.y.z", '.'), "."), "x.y.z");
}

}  // namespace
}  // namespace dfc
