#include "common/log/csv_table.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>

#include "common/text.h"

namespace dfc::logging {
namespace {

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? comma : comma - start));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

// A cell's value: NaN when empty; false when it is not one whole number.
bool ParseCell(const std::string& raw, double* out) {
  const std::string cell = Trim(raw);
  if (cell.empty()) {
    *out = NAN;
    return true;
  }
  char* end = nullptr;
  errno = 0;
  *out = std::strtod(cell.c_str(), &end);
  // ERANGE on underflow still gives the nearest value (0 or a denormal), which is what a log means.
  return end == cell.c_str() + cell.size() && (errno == 0 || std::abs(*out) < 1);
}

}  // namespace

const std::vector<double>* CsvTable::Find(const std::string& name) const {
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] == name) return &values[c];
  }
  return nullptr;
}

StatusOr<const std::vector<double>*> CsvTable::Require(const std::string& name) const {
  if (const std::vector<double>* column = Find(name)) return column;
  std::string have;
  for (const std::string& c : columns) have += (have.empty() ? "" : ", ") + c;
  return Status::Error(path + " has no column \"" + name + "\" (its columns: " + have + ")");
}

StatusOr<CsvTable> ReadCsvTable(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error("cannot open " + path + ": " + std::strerror(errno));
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) return Status::Error("cannot read " + path + ": " + std::strerror(errno));

  CsvTable table;
  table.path = path;
  std::size_t start = 0;
  int line_number = 0;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    const bool complete = nl != std::string::npos;
    std::string line = text.substr(start, complete ? nl - start : std::string::npos);
    start = complete ? nl + 1 : text.size();
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    const std::vector<std::string> cells = SplitCells(line);
    const std::string where = path + " line " + std::to_string(line_number);

    if (table.columns.empty()) {
      std::set<std::string> seen;
      for (const std::string& raw : cells) {
        const std::string name = Trim(raw);
        if (name.empty()) return Status::Error(where + ": the header has an empty column name");
        if (!seen.insert(name).second) {
          return Status::Error(where + ": the header names column \"" + name + "\" twice");
        }
        table.columns.push_back(name);
      }
      table.values.resize(table.columns.size());
      continue;
    }
    if (cells.size() != table.columns.size()) {
      if (!complete) break;  // a row still being written
      return Status::Error(where + " has " + std::to_string(cells.size()) +
                           " cells; the header has " + std::to_string(table.columns.size()) +
                           " columns");
    }
    std::vector<double> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!ParseCell(cells[c], &row[c])) {
        if (!complete) return table;  // a number cut off mid-write
        return Status::Error(where + ", column \"" + table.columns[c] + "\": \"" + cells[c] +
                             "\" is not a number");
      }
    }
    for (std::size_t c = 0; c < cells.size(); ++c) table.values[c].push_back(row[c]);
  }
  if (table.columns.empty()) return Status::Error(path + " is empty: no header row");
  return table;
}

}  // namespace dfc::logging
