// Test-only helpers for the datasets tests: a per-test temporary folder, file
// writing, and the location of the shared real data.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::datasets::testing {

// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("signmap_datasets_") + info->test_suite_name() + "_" +
                       info->name() + "_" + std::to_string(::getpid());
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  // Path of `relative` inside the folder.
  std::string Path(const std::string& relative) const { return (path_ / relative).string(); }
  // Writes `content` (bytes as given) to `relative`, creating parent folders.
  std::string Write(const std::string& relative, const std::string& content) const {
    const std::filesystem::path p = path_ / relative;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << content;
    return p.string();
  }
  std::string dir() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

// The shared data folder (SIGNMAP_SHARED_DATA_DIR), or "" when it is absent.
inline std::string SharedDataDir(const std::string& sub) {
  const std::filesystem::path p = std::filesystem::path(SIGNMAP_SHARED_DATA_DIR) / sub;
  std::error_code ec;
  return std::filesystem::exists(p, ec) ? p.string() : std::string();
}

#define SIGNMAP_REQUIRE_SHARED_DATA(var, sub)                                        \
  const std::string var = ::signmap::datasets::testing::SharedDataDir(sub);          \
  if (var.empty()) {                                                                 \
    GTEST_SKIP() << "no shared data at " << SIGNMAP_SHARED_DATA_DIR << "/" << (sub); \
  }

inline const absl::Status& GetStatus(const absl::Status& status) { return status; }
template <typename T>
const absl::Status& GetStatus(const absl::StatusOr<T>& status_or) {
  return status_or.status();
}

// Matches a non-OK status with `code` whose message contains `substring`.
MATCHER_P2(StatusIs, code, substring, "") {
  const absl::Status& status = GetStatus(arg);
  *result_listener << "status: " << status;
  return status.code() == code &&
         status.message().find(std::string(substring)) != std::string::npos;
}

// Matches an OK StatusOr whose value matches `inner`; on error prints the
// status instead of aborting the test binary.
MATCHER_P(IsOkAndHolds, inner, "") {
  if (!arg.ok()) {
    *result_listener << "status: " << arg.status();
    return false;
  }
  return ::testing::ExplainMatchResult(inner, *arg, result_listener);
}

}  // namespace signmap::datasets::testing
