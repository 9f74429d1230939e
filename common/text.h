// Small text helpers shared by the config parser, the CSV and metrics-log readers: trimming
// blanks, splitting at a separator, joining. Free functions on values; safe to call from any
// thread.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dfc {

// `s` without leading and trailing blanks (space, tab, CR, LF); "" when it is all blanks.
std::string Trim(std::string_view s);

// The pieces of `s` between `sep`s, empty pieces kept: Split("a,,b", ',') is {"a", "", "b"},
// Split("", ',') is {""}.
std::vector<std::string> Split(std::string_view s, char sep);

// The parts with `sep` between them.
std::string Join(const std::vector<std::string>& parts, std::string_view sep);

}  // namespace dfc
