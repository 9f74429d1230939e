// Small readers of the files runs write, for tests: a whole file, the data rows of a CSV (its
// header not counted, blank lines skipped), a CSV's header line.
#pragma once

#include <fstream>
#include <iterator>
#include <string>

namespace dfc::testing {

inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// -1 when the file is missing; 0 for a header alone.
inline int CsvRows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  int rows = -1;  // the header
  while (std::getline(in, line)) rows += !line.empty();
  return rows;
}

inline std::string CsvHeader(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace dfc::testing
