// Test fixtures for the npy / npz / OGBench tests: a fresh temporary directory per test, raw file
// and zip writers for files our own writers would refuse to produce (corrupt members, non-npy
// data), and an assertion that an error names what it should. Header-only; single-threaded.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <zip.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "common/status.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay::testing {

using dfc::testing::ScopedTempDir;

inline void WriteBytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << "writing " << path;
}

inline void WriteBytes(const std::string& path, const std::string& text) {
  WriteBytes(path, std::vector<char>(text.begin(), text.end()));
}

inline std::vector<char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A zip whose members hold arbitrary bytes (stored), bypassing WriteNpz's npy serialisation.
inline void WriteZipMembers(const std::string& path,
                            const std::vector<std::pair<std::string, std::vector<char>>>& members) {
  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  ASSERT_NE(archive, nullptr) << "zip_open " << path << " failed with code " << code;
  for (const auto& [name, bytes] : members) {
    zip_source_t* source = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    ASSERT_NE(source, nullptr);
    const zip_int64_t index = zip_file_add(archive, name.c_str(), source, 0);
    ASSERT_GE(index, 0) << zip_strerror(archive);
    zip_set_file_compression(archive, static_cast<zip_uint64_t>(index), ZIP_CM_STORE, 0);
  }
  ASSERT_EQ(zip_close(archive), 0) << zip_strerror(archive);
}

// Success when `status` is an error whose message contains every one of `parts`.
inline ::testing::AssertionResult ErrorMentions(const Status& status,
                                                std::initializer_list<std::string> parts) {
  if (status.ok()) return ::testing::AssertionFailure() << "expected an error, got ok";
  for (const std::string& part : parts) {
    if (status.message().find(part) == std::string::npos) {
      return ::testing::AssertionFailure()
             << "error does not mention \"" << part << "\": " << status.message();
    }
  }
  return ::testing::AssertionSuccess() << status.message();
}

}  // namespace dfc::replay::testing
