// Test helper: where the tests find the public data sets, and what a test does when they are not
// there. The data sit beside the repository (../shared/data from its root, as in the workplace);
// CARBENCH_SHARED_DATA_DIR (configure time, see tests/CMakeLists.txt) points elsewhere.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace carbench::test_support {

// The public data sets (laser_logs/, posegraph/, reference/ under slam/); $CARBENCH_SHARED_DATA_DIR
// at run time overrides the configured folder.
inline std::string sharedDataDir() {
  const char* env = std::getenv("CARBENCH_SHARED_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : CARBENCH_SHARED_DATA_DIR;
}

// True under CI (CI=true): a test that needs data it cannot find fails there instead of skipping,
// so a moved data folder cannot turn the real-data tests into silent passes.
inline bool inCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && (std::string(ci) == "true" || std::string(ci) == "1");
}

}  // namespace carbench::test_support

// In a TEST: skips (fails under CI) when `path` does not exist, naming it.
#define REQUIRE_DATA(path)                                                                                     \
  do {                                                                                                         \
    const std::string require_data_path_ = (path);                                                             \
    if (!std::filesystem::exists(require_data_path_)) {                                                        \
      if (::carbench::test_support::inCi()) FAIL() << require_data_path_ << " not present (CI=true: required)"; \
      GTEST_SKIP() << require_data_path_ << " not present (the public data sets: CARBENCH_SHARED_DATA_DIR)";  \
    }                                                                                                          \
  } while (false)
