#include "common/log/metrics_log.h"

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "common/atomic_file.h"
#include "common/text.h"

namespace dfc::logging {
namespace {

namespace fs = std::filesystem;

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The complete ('\n'-terminated) lines of a file; a crash can leave a partial last line, which is
// dropped. A missing file has no lines.
StatusOr<std::vector<std::string>> ReadCompleteLines(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::vector<std::string>{};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error("cannot open " + path + " to resume: " + std::strerror(errno));
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1) {
    lines.push_back(text.substr(start, nl - start));
  }
  return lines;
}

bool ParseInt(const std::string& s, std::int64_t* out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size();
}

// Replaces `path` with `lines` atomically (common/atomic_file.h), so a crash while resuming leaves
// the old log or the truncated one.
Status RewriteLines(const std::string& path, const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) {
    text += line;
    text += '\n';
  }
  DFC_RETURN_IF_ERROR_CTX(WriteFileAtomically(path, text), "cannot rewrite the log to resume");
  return Status::Ok();
}

}  // namespace

std::string FormatCsvNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, ec == std::errc() ? end : buf);
}

StatusOr<MetricsLog> MetricsLog::Open(const std::string& dir, const std::string& name, bool resume,
                                      std::optional<std::int64_t> resume_step, Clock clock) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::Error("cannot create log directory " + dir + ": " + ec.message());
  MetricsLog log;
  log.csv_path_ = (fs::path(dir) / (name + ".csv")).string();
  log.jsonl_path_ = (fs::path(dir) / (name + ".jsonl")).string();
  log.clock_ = clock ? std::move(clock) : Clock(SteadySeconds);

  if (resume) {
    // CSV: the header restores the columns; rows at or after resume_step go.
    DFC_ASSIGN_OR_RETURN(auto csv, ReadCompleteLines(log.csv_path_));
    std::vector<std::string> kept;
    if (!csv.empty()) {
      const std::vector<std::string> header = Split(csv.front(), ',');
      if (header.size() < 2 || header[0] != "step" || header[1] != "wall_s") {
        return Status::Error(log.csv_path_ + ": the header '" + csv.front() +
                             "' does not start with step,wall_s: not a dfc metrics log");
      }
      log.columns_.assign(header.begin() + 2, header.end());
      for (std::size_t i = 0; i < log.columns_.size(); ++i) log.column_index_[log.columns_[i]] = i;
      log.header_written_ = true;
      kept.push_back(csv.front());
      for (std::size_t i = 1; i < csv.size(); ++i) {
        const std::string& line = csv[i];
        const std::vector<std::string> cells = Split(line, ',');
        std::int64_t step;
        if (cells.size() != header.size() || !ParseInt(cells[0], &step)) {
          return Status::Error(log.csv_path_ + " line " + std::to_string(i + 1) + ": '" + line +
                               "' is not a row of " + std::to_string(header.size()) +
                               " cells starting with an integer step");
        }
        if (resume_step && step >= *resume_step) continue;
        log.wall_offset_ = std::strtod(cells[1].c_str(), nullptr);
        kept.push_back(line);
      }
    }
    // Rewritten even when no row goes: that also drops a partial last line (or header).
    if (fs::exists(log.csv_path_, ec)) DFC_RETURN_IF_ERROR(RewriteLines(log.csv_path_, kept));
    // JSONL: the same rows, by their "step".
    DFC_ASSIGN_OR_RETURN(auto jsonl, ReadCompleteLines(log.jsonl_path_));
    if (fs::exists(log.jsonl_path_, ec)) {
      kept.clear();
      for (std::size_t i = 0; i < jsonl.size(); ++i) {
        const std::string& line = jsonl[i];
        const nlohmann::json row = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
        if (row.is_discarded() || !row.is_object() || !row.contains("step") ||
            !row["step"].is_number_integer()) {
          return Status::Error(log.jsonl_path_ + " line " + std::to_string(i + 1) + ": '" + line +
                               "' is not a JSON object with an integer \"step\"");
        }
        if (resume_step && row["step"].get<std::int64_t>() >= *resume_step) continue;
        if (row.contains("wall_s") && row["wall_s"].is_number()) {
          log.wall_offset_ = std::max(log.wall_offset_, row["wall_s"].get<double>());
        }
        kept.push_back(line);
      }
      DFC_RETURN_IF_ERROR(RewriteLines(log.jsonl_path_, kept));
    }
  }

  const char* mode = resume ? "ab" : "wb";
  log.csv_.reset(std::fopen(log.csv_path_.c_str(), mode));
  if (!log.csv_) return Status::Error("cannot open " + log.csv_path_ + ": " + std::strerror(errno));
  log.jsonl_.reset(std::fopen(log.jsonl_path_.c_str(), mode));
  if (!log.jsonl_) {
    return Status::Error("cannot open " + log.jsonl_path_ + ": " + std::strerror(errno));
  }
  log.open_time_ = log.clock_();
  return log;
}

Status MetricsLog::CheckName(const std::string& name) const {
  if (name.empty() || name == "step" || name == "wall_s" ||
      name.find_first_of(",\"\n\r") != std::string::npos) {
    return Status::Error("metric name '" + name + "' for " + csv_path_ +
                         " is empty, reserved (step, wall_s) or holds a character a CSV header "
                         "cannot (',', '\"', newline)");
  }
  return Status::Ok();
}

Status MetricsLog::Log(std::int64_t step,
                       const std::vector<std::pair<std::string, double>>& values) {
  if (!header_written_) {
    // The first row fixes the columns, in the order given.
    std::vector<std::string> columns;
    std::unordered_map<std::string, std::size_t> index;
    for (const auto& [name, value] : values) {
      DFC_RETURN_IF_ERROR(CheckName(name));
      if (!index.emplace(name, columns.size()).second) {
        return Status::Error("metric '" + name + "' given twice in one row of " + csv_path_);
      }
      columns.push_back(name);
    }
    std::string header = "step,wall_s";
    for (const std::string& c : columns) header += "," + c;
    header += "\n";
    if (std::fputs(header.c_str(), csv_.get()) < 0) {
      return Status::Error("cannot write " + csv_path_ + ": " + std::strerror(errno));
    }
    columns_ = std::move(columns);
    column_index_ = std::move(index);
    header_written_ = true;
  }
  std::vector<const double*> cells(columns_.size(), nullptr);
  for (const auto& [name, value] : values) {
    const auto it = column_index_.find(name);
    if (it == column_index_.end()) {
      std::string known;
      for (const std::string& c : columns_) known += (known.empty() ? "" : ", ") + c;
      return Status::Error("metric '" + name + "' at step " + std::to_string(step) +
                           " is not a column of " + csv_path_ +
                           " (the first row fixed them: " + (known.empty() ? "none" : known) +
                           "); log every metric from the first row on, CSV cannot grow columns");
    }
    if (cells[it->second] != nullptr) {
      return Status::Error("metric '" + name + "' given twice in one row of " + csv_path_);
    }
    cells[it->second] = &value;
  }
  // Millisecond resolution: enough for metrics, and keeps the files readable.
  const double wall_s = std::round((wall_offset_ + clock_() - open_time_) * 1000.0) / 1000.0;
  return WriteRow(step, wall_s, cells);
}

Status MetricsLog::WriteRow(std::int64_t step, double wall_s,
                            const std::vector<const double*>& cells) {
  std::string csv = std::to_string(step) + "," + FormatCsvNumber(wall_s);
  nlohmann::ordered_json json;
  json["step"] = step;
  json["wall_s"] = wall_s;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    csv += ",";
    if (cells[i] == nullptr) continue;
    csv += FormatCsvNumber(*cells[i]);
    json[columns_[i]] = *cells[i];  // nlohmann writes NaN and infinities as null
  }
  csv += "\n";
  const std::string line = json.dump() + "\n";
  std::fwrite(csv.data(), 1, csv.size(), csv_.get());
  if (std::fflush(csv_.get()) != 0 || std::ferror(csv_.get())) {
    return Status::Error("cannot write " + csv_path_ + ": " + std::strerror(errno));
  }
  std::fwrite(line.data(), 1, line.size(), jsonl_.get());
  if (std::fflush(jsonl_.get()) != 0 || std::ferror(jsonl_.get())) {
    return Status::Error("cannot write " + jsonl_path_ + ": " + std::strerror(errno));
  }
  return Status::Ok();
}

}  // namespace dfc::logging
