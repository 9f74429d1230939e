// CsvTable / ReadCsvTable: a numeric CSV file read back into columns, for the logs MetricsLog
// writes (metrics_log.h: a header row of names, then rows of numbers, an empty cell where a row
// has no value) and for hand-written files in the same shape.
//
//   step,wall_s,loss        columns  {"step", "wall_s", "loss"}
//   1000,12.5,0.123         values   {{1000, 2000}, {12.5, 25.1}, {0.123, NaN}}
//   2000,25.1,
//
// Cells are numbers as strtod reads them ("1e-07", "nan", "inf", "-inf"), surrounding spaces
// allowed; an empty cell is NaN (missing). There is no quoting: MetricsLog refuses names that
// would need it. A trailing '\r' (a file saved on Windows) is ignored, and so are blank lines.
// A last line without its '\n' is kept if it is a whole row and dropped otherwise, so that a log
// being written by a live run reads as its complete rows.
//
// Thread-safety: ReadCsvTable is a pure function of the file; a CsvTable is a plain value.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::logging {

struct CsvTable {
  std::string path;                         // the file it came from, for error messages
  std::vector<std::string> columns;         // header names, in file order
  std::vector<std::vector<double>> values;  // values[c][r]: column c, data row r

  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
  // The column called `name`, or nullptr.
  const std::vector<double>* Find(const std::string& name) const;
  // The column called `name`, or an error naming the file, the column and the columns it has.
  StatusOr<const std::vector<double>*> Require(const std::string& name) const;
};

// Errors name the file and, for a bad row, its line number and the offending cell: a missing or
// unreadable file, an empty file (no header), an empty or repeated column name, a row with the
// wrong number of cells, a cell that is not a number.
StatusOr<CsvTable> ReadCsvTable(const std::string& path);

}  // namespace dfc::logging
