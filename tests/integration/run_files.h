// Reading what a run leaves on disk, for the multi-process tests: whole files, the replay's final
// counters line (logs/replay.log: "replay: stopped; key value ..."), and our CSV logs (eval.csv,
// metrics.csv) as rows of numbers by column name.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace dfc::testing {

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// "key value" pairs of the replay's last "stopped;" line.
inline std::map<std::string, long long> ReplayCounters(const std::string& replay_log) {
  std::map<std::string, long long> out;
  const std::string text = Slurp(replay_log);
  const std::size_t at = text.rfind("replay: stopped;");
  if (at == std::string::npos) return out;
  std::istringstream in(text.substr(at + 16, text.find('\n', at) - at - 16));
  std::string key;
  long long value;
  while (in >> key >> value) out[key] = value;
  return out;
}

struct CsvRows {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  double At(std::size_t r, const std::string& column) const {
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c] == column) return rows[r][c];
    }
    ADD_FAILURE() << "no column " << column;
    return 0;
  }
};

inline CsvRows ReadCsv(const std::string& path) {
  CsvRows t;
  std::istringstream in(Slurp(path));
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    return cells;
  };
  if (!std::getline(in, line)) return t;
  t.header = split(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    for (const auto& c : split(line)) row.push_back(c.empty() ? NAN : std::stod(c));
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace dfc::testing
