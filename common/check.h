// DFC_CHECK(cond) << "message": aborts with the file, line, condition and message when cond is
// false. For programmer errors only (a violated precondition); errors the world can cause (a bad
// file, a dead peer, a bad config) return a Status instead (docs/architecture.md, "Conventions").
#pragma once

#include <cstdlib>
#include <iostream>
#include <sstream>

namespace dfc::internal {

class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition) {
    stream_ << file << ":" << line << ": check failed: " << condition << ": ";
  }
  [[noreturn]] ~CheckFailure() {
    std::cerr << stream_.str() << std::endl;
    std::abort();
  }
  template <typename V>
  CheckFailure& operator<<(const V& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};

}  // namespace dfc::internal

#define DFC_CHECK(condition) \
  if (condition) {           \
  } else                     \
    ::dfc::internal::CheckFailure(__FILE__, __LINE__, #condition)
