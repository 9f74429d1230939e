// ReadCsvTable on real files: MetricsLog's own output reads back column by column (an empty cell
// as NaN, "nan" / "inf" as written), hand-written quirks (spaces, CRLF, blank lines) are accepted,
// a half-written last row is dropped, and every malformed file is an error naming the file, the
// line and the column.
#include "common/log/csv_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "common/log/metrics_log.h"
#include "tests/support/temp_dir.h"

namespace dfc::logging {
namespace {

using dfc::testing::ScopedTempDir;

std::string Write(const ScopedTempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.File(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(CsvTableTest, ReadsBackWhatMetricsLogWrote) {
  ScopedTempDir dir;
  double now = 0;
  auto log = MetricsLog::Open(dir.path(), "metrics", false, std::nullopt, [&] { return now; });
  ASSERT_TRUE(log.ok()) << log.status().message();
  now = 1.5;
  ASSERT_TRUE(log->Log(10, {{"loss", 0.25}, {"q", -3.0}}).ok());
  now = 3.0;
  ASSERT_TRUE(log->Log(20, {{"q", INFINITY}}).ok());  // loss missing: an empty cell

  auto t = ReadCsvTable(dir.File("metrics.csv"));
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->columns, (std::vector<std::string>{"step", "wall_s", "loss", "q"}));
  ASSERT_EQ(t->rows(), 2u);
  EXPECT_EQ(*t->Find("step"), (std::vector<double>{10, 20}));
  EXPECT_EQ(*t->Find("wall_s"), (std::vector<double>{1.5, 3.0}));
  EXPECT_DOUBLE_EQ((*t->Find("loss"))[0], 0.25);
  EXPECT_TRUE(std::isnan((*t->Find("loss"))[1]));
  EXPECT_EQ((*t->Find("q"))[1], INFINITY);
  EXPECT_EQ(t->Find("nope"), nullptr);
}

TEST(CsvTableTest, AcceptsSpacesCrlfAndBlankLinesAndDropsAHalfWrittenLastRow) {
  ScopedTempDir dir;
  auto t = ReadCsvTable(Write(dir, "a.csv", "step, success\r\n\r\n0, 10\r\n1000 ,nan\r\n2000,3"));
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->columns, (std::vector<std::string>{"step", "success"}));
  ASSERT_EQ(t->rows(), 3u);  // the unterminated "2000,3" is a whole row: kept
  EXPECT_TRUE(std::isnan((*t->Find("success"))[1]));
  EXPECT_EQ((*t->Find("success"))[2], 3);

  auto cut = ReadCsvTable(Write(dir, "b.csv", "step,a,b\n1,2,3\n4,5"));  // a row being written
  ASSERT_TRUE(cut.ok()) << cut.status().message();
  EXPECT_EQ(cut->rows(), 1u);
}

TEST(CsvTableTest, RequireNamesTheFileTheColumnAndTheColumnsItHas) {
  ScopedTempDir dir;
  const std::string path = Write(dir, "eval.csv", "step,success\n1,2\n");
  auto t = ReadCsvTable(path);
  ASSERT_TRUE(t.ok());
  auto missing = t->Require("return_mean");
  ASSERT_FALSE(missing.ok());
  const std::string& m = missing.status().message();
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("\"return_mean\""), std::string::npos) << m;
  EXPECT_NE(m.find("step, success"), std::string::npos) << m;
  ASSERT_TRUE(t->Require("success").ok());
}

TEST(CsvTableTest, MalformedFilesAreErrorsNamingWhere) {
  ScopedTempDir dir;
  struct Case {
    const char* text;
    const char* expect;
  };
  for (const Case& c : {Case{"", "no header"}, Case{"step,,x\n", "empty column name"},
                        Case{"step,a,a\n", "\"a\" twice"}, Case{"step,a\n1,2,3\n", "line 2 has 3"},
                        Case{"step,a\n1,2\n3,abc\n", "line 3, column \"a\": \"abc\""}}) {
    const std::string path = Write(dir, "bad.csv", c.text);
    auto t = ReadCsvTable(path);
    ASSERT_FALSE(t.ok()) << c.text;
    EXPECT_NE(t.status().message().find(c.expect), std::string::npos) << t.status().message();
    EXPECT_NE(t.status().message().find(path), std::string::npos) << t.status().message();
  }
  auto none = ReadCsvTable(dir.File("missing.csv"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("missing.csv"), std::string::npos);
}

}  // namespace
}  // namespace dfc::logging
