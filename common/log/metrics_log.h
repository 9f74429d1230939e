// MetricsLog: one run's scalar metrics, written twice in a directory: DIR/NAME.csv (a header row,
// then one row per Log call; for spreadsheets and pandas) and DIR/NAME.jsonl (one JSON object per
// line; for tools that want names with every value).
//
//   DIR/NAME.csv     step,wall_s,loss,q
//                    1000,12.5,0.123,-12.3
//                    2000,25.1,,-11.9          <- a metric missing from a row: an empty cell
//   DIR/NAME.jsonl   {"step":1000,"wall_s":12.5,"loss":0.123,"q":-12.3}
//                    {"step":2000,"wall_s":25.1,"q":-11.9}   <- missing: left out
//
// The first Log call fixes the columns (CSV cannot grow columns later): later rows may leave
// metrics out, but a metric the first row did not have is an error naming it. Non-finite values
// are "nan" / "inf" / "-inf" in the CSV and null in the JSON (JSON has no NaN). wall_s is the
// seconds since Open, plus the last wall_s already in the files when resuming.
//
// Call order: Open, then Log per evaluation / logging step. Both files are flushed after every row,
// so a crashed process loses at most the row it was writing (flushed to the OS, not fsynced: a
// power loss may lose more). Resume: Open(..., resume = true, resume_step = S) reopens the files,
// restores the columns from the CSV header and drops every row with step >= S (the steps the
// resumed run will log again), so the logs never hold a step twice; a partial last line left by
// a crash is dropped too.
//
// Thread-safety: none; one MetricsLog per run, used by one thread. Movable, not copyable.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/status.h"

namespace dfc::logging {

class MetricsLog {
 public:
  // Seconds on a monotonic clock; injectable so tests see exact wall_s values.
  using Clock = std::function<double()>;

  // Opens DIR/NAME.csv and DIR/NAME.jsonl, creating DIR if needed. resume = false starts both
  // files afresh (truncating old ones). resume = true appends to existing files (or creates them),
  // first dropping rows with step >= *resume_step when one is given. A null clock means
  // std::chrono::steady_clock.
  static StatusOr<MetricsLog> Open(const std::string& dir, const std::string& name, bool resume,
                                   std::optional<std::int64_t> resume_step = std::nullopt,
                                   Clock clock = nullptr);

  // Appends one row to both files and flushes them. Errors: a name the first row did not have, a
  // name given twice, a name that is "step"/"wall_s" or holds characters a CSV header cannot
  // (',', '"', newlines), a failed write.
  Status Log(std::int64_t step, const std::vector<std::pair<std::string, double>>& values);

  // The metric columns (without step and wall_s); empty until the first row fixes them.
  const std::vector<std::string>& columns() const { return columns_; }
  const std::string& csv_path() const { return csv_path_; }
  const std::string& jsonl_path() const { return jsonl_path_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  using File = std::unique_ptr<std::FILE, FileCloser>;

  MetricsLog() = default;
  Status CheckName(const std::string& name) const;
  Status WriteRow(std::int64_t step, double wall_s, const std::vector<const double*>& cells);

  std::string csv_path_;
  std::string jsonl_path_;
  File csv_;
  File jsonl_;
  bool header_written_ = false;
  std::vector<std::string> columns_;
  std::unordered_map<std::string, std::size_t> column_index_;
  Clock clock_;
  double open_time_ = 0;
  double wall_offset_ = 0;  // the last wall_s already in the files (resume)
};

// Shortest text that reads back as `value` ("0.123", "1000", "1e-07"), or "nan" / "inf" / "-inf".
std::string FormatCsvNumber(double value);

}  // namespace dfc::logging
