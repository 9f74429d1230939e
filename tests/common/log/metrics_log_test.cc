// MetricsLog: the exact CSV and JSONL bytes (header, rows, empty cells, nan/null), column errors,
// and resume (rows at or after the resume step dropped, header kept, partial lines repaired,
// wall time continued).
#include "common/log/metrics_log.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "tests/support/temp_dir.h"

namespace dfc::logging {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void AppendText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::app) << text;
}

// A clock the test moves by hand.
struct FakeClock {
  double now = 100.0;
  MetricsLog::Clock fn() {
    return [this] { return now; };
  }
};

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Rows at steps 1000, 2000, 3000 at wall_s 1.5, 3, 4.
void WriteThreeRows(const std::string& dir, FakeClock& clock) {
  StatusOr<MetricsLog> log = MetricsLog::Open(dir, "train", false, std::nullopt, clock.fn());
  ASSERT_TRUE(log.ok()) << log.status().message();
  clock.now = 101.5;
  ASSERT_TRUE(log->Log(1000, {{"loss", 0.5}, {"q", -12.25}}).ok());
  clock.now = 103.0;
  ASSERT_TRUE(log->Log(2000, {{"q", 3.0}}).ok());
  clock.now = 104.0;
  ASSERT_TRUE(log->Log(3000, {{"q", kInf}, {"loss", kNan}}).ok());
}

TEST(MetricsLog, WritesCsvAndJsonlExactly) {
  testing::ScopedTempDir dir;
  FakeClock clock;
  WriteThreeRows(dir.path(), clock);
  EXPECT_EQ(ReadText(dir.File("train.csv")),
            "step,wall_s,loss,q\n"
            "1000,1.5,0.5,-12.25\n"
            "2000,3,,3\n"
            "3000,4,nan,inf\n");
  EXPECT_EQ(ReadText(dir.File("train.jsonl")),
            "{\"step\":1000,\"wall_s\":1.5,\"loss\":0.5,\"q\":-12.25}\n"
            "{\"step\":2000,\"wall_s\":3.0,\"q\":3.0}\n"
            "{\"step\":3000,\"wall_s\":4.0,\"loss\":null,\"q\":null}\n");
}

TEST(MetricsLog, RowsAreOnDiskBeforeTheNextLog) {
  testing::ScopedTempDir dir;
  FakeClock clock;
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "run", false, std::nullopt, clock.fn());
  ASSERT_TRUE(log.ok());
  ASSERT_TRUE(log->Log(1, {{"x", 2.0}}).ok());
  // Still open: whatever a crash now would leave is already complete.
  EXPECT_EQ(ReadText(log->csv_path()), "step,wall_s,x\n1,0,2\n");
  EXPECT_EQ(ReadText(log->jsonl_path()), "{\"step\":1,\"wall_s\":0.0,\"x\":2.0}\n");
  EXPECT_EQ(log->columns(), (std::vector<std::string>{"x"}));
}

TEST(MetricsLog, UnknownMetricIsAnErrorNamingIt) {
  testing::ScopedTempDir dir;
  FakeClock clock;
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "train", false, std::nullopt, clock.fn());
  ASSERT_TRUE(log.ok());
  ASSERT_TRUE(log->Log(1000, {{"loss", 1.0}}).ok());
  const Status s = log->Log(2000, {{"loss", 2.0}, {"entropy", 0.1}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("metric 'entropy'"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(dir.File("train.csv")), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("loss"), std::string::npos) << s.message();
  // The refused row wrote nothing to either file.
  EXPECT_EQ(ReadText(dir.File("train.csv")), "step,wall_s,loss\n1000,0,1\n");
  EXPECT_EQ(ReadText(dir.File("train.jsonl")), "{\"step\":1000,\"wall_s\":0.0,\"loss\":1.0}\n");
}

TEST(MetricsLog, RefusesDuplicateAndReservedNames) {
  testing::ScopedTempDir dir;
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "train", false);
  ASSERT_TRUE(log.ok());
  EXPECT_FALSE(log->Log(1, {{"a", 1.0}, {"a", 2.0}}).ok());
  EXPECT_FALSE(log->Log(1, {{"step", 1.0}}).ok());
  EXPECT_FALSE(log->Log(1, {{"wall_s", 1.0}}).ok());
  const Status s = log->Log(1, {{"a,b", 1.0}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'a,b'"), std::string::npos) << s.message();
  EXPECT_EQ(ReadText(dir.File("train.csv")), "");  // no header until a row is accepted
  ASSERT_TRUE(log->Log(1, {{"a", 1.0}}).ok());
  EXPECT_FALSE(log->Log(2, {{"a", 1.0}, {"a", 1.0}}).ok());
}

TEST(MetricsLog, ResumeDropsRowsAtAndAfterResumeStep) {
  testing::ScopedTempDir dir;
  FakeClock clock;
  WriteThreeRows(dir.path(), clock);
  clock.now = 500.0;  // a new process: its clock has nothing to do with the old one's
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "train", true, 2000, clock.fn());
  ASSERT_TRUE(log.ok()) << log.status().message();
  EXPECT_EQ(log->columns(), (std::vector<std::string>{"loss", "q"}));
  EXPECT_EQ(ReadText(dir.File("train.csv")), "step,wall_s,loss,q\n1000,1.5,0.5,-12.25\n");
  EXPECT_EQ(ReadText(dir.File("train.jsonl")),
            "{\"step\":1000,\"wall_s\":1.5,\"loss\":0.5,\"q\":-12.25}\n");

  clock.now = 502.0;  // wall_s continues from the last kept row: 1.5 + 2
  ASSERT_TRUE(log->Log(2000, {{"loss", 0.25}, {"q", 1.0}}).ok());
  EXPECT_EQ(ReadText(dir.File("train.csv")),
            "step,wall_s,loss,q\n1000,1.5,0.5,-12.25\n2000,3.5,0.25,1\n");
  EXPECT_EQ(ReadText(dir.File("train.jsonl")),
            "{\"step\":1000,\"wall_s\":1.5,\"loss\":0.5,\"q\":-12.25}\n"
            "{\"step\":2000,\"wall_s\":3.5,\"loss\":0.25,\"q\":1.0}\n");
}

TEST(MetricsLog, ResumeKeepsHeaderAndColumnsWhenEveryRowGoes) {
  testing::ScopedTempDir dir;
  FakeClock clock;
  WriteThreeRows(dir.path(), clock);
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "train", true, 0, clock.fn());
  ASSERT_TRUE(log.ok()) << log.status().message();
  EXPECT_EQ(ReadText(dir.File("train.csv")), "step,wall_s,loss,q\n");
  EXPECT_EQ(ReadText(dir.File("train.jsonl")), "");
  // The restored header still fixes the columns.
  const Status s = log->Log(0, {{"entropy", 1.0}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'entropy'"), std::string::npos) << s.message();
  ASSERT_TRUE(log->Log(0, {{"q", 2.0}}).ok());
  EXPECT_EQ(ReadText(dir.File("train.csv")), "step,wall_s,loss,q\n0,0,,2\n");
}

TEST(MetricsLog, ResumeWithoutStepKeepsRowsAndDropsPartialLines) {
  testing::ScopedTempDir dir;
  FakeClock clock;
  WriteThreeRows(dir.path(), clock);
  // What a crash in the middle of a row leaves.
  AppendText(dir.File("train.csv"), "4000,5.2,0.");
  AppendText(dir.File("train.jsonl"), "{\"step\":4000,\"wal");
  clock.now = 0.0;
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "train", true, std::nullopt, clock.fn());
  ASSERT_TRUE(log.ok()) << log.status().message();
  clock.now = 1.0;
  ASSERT_TRUE(log->Log(4000, {{"loss", 0.125}}).ok());
  EXPECT_EQ(ReadText(dir.File("train.csv")),
            "step,wall_s,loss,q\n"
            "1000,1.5,0.5,-12.25\n"
            "2000,3,,3\n"
            "3000,4,nan,inf\n"
            "4000,5,0.125,\n");
  const std::string jsonl = ReadText(dir.File("train.jsonl"));
  EXPECT_EQ(jsonl.substr(jsonl.rfind('{')), "{\"step\":4000,\"wall_s\":5.0,\"loss\":0.125}\n");
  EXPECT_EQ(std::count(jsonl.begin(), jsonl.end(), '\n'), 4);
}

TEST(MetricsLog, ResumeWithoutFilesStartsFresh) {
  testing::ScopedTempDir dir;
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.File("new/logs"), "eval", true, 5000);
  ASSERT_TRUE(log.ok()) << log.status().message();
  EXPECT_TRUE(log->columns().empty());
  ASSERT_TRUE(log->Log(5000, {{"return", 12.5}}).ok());
  const std::string csv = ReadText(dir.File("new/logs/eval.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "step,wall_s,return");
}

TEST(MetricsLog, OpenWithoutResumeReplacesOldFiles) {
  testing::ScopedTempDir dir;
  FakeClock clock;
  WriteThreeRows(dir.path(), clock);
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "train", false, std::nullopt, clock.fn());
  ASSERT_TRUE(log.ok());
  EXPECT_EQ(ReadText(dir.File("train.csv")), "");
  EXPECT_EQ(ReadText(dir.File("train.jsonl")), "");
  ASSERT_TRUE(log->Log(1, {{"other", 1.0}}).ok());  // a new column set
  EXPECT_EQ(ReadText(dir.File("train.csv")), "step,wall_s,other\n1,0,1\n");
}

TEST(MetricsLog, ResumeRefusesAForeignCsv) {
  testing::ScopedTempDir dir;
  AppendText(dir.File("train.csv"), "a,b,c\n1,2,3\n");
  StatusOr<MetricsLog> log = MetricsLog::Open(dir.path(), "train", true);
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.status().message().find(dir.File("train.csv")), std::string::npos)
      << log.status().message();
}

TEST(MetricsLog, FormatCsvNumber) {
  EXPECT_EQ(FormatCsvNumber(0.123), "0.123");
  EXPECT_EQ(FormatCsvNumber(1000.0), "1000");
  EXPECT_EQ(FormatCsvNumber(-12.25), "-12.25");
  EXPECT_EQ(FormatCsvNumber(1e-7), "1e-07");
  EXPECT_EQ(FormatCsvNumber(0.1 + 0.2), "0.30000000000000004");  // round-trips exactly
  EXPECT_EQ(FormatCsvNumber(kNan), "nan");
  EXPECT_EQ(FormatCsvNumber(kInf), "inf");
  EXPECT_EQ(FormatCsvNumber(-kInf), "-inf");
}

}  // namespace
}  // namespace dfc::logging
