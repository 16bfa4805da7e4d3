// Test helpers of signmap::semantic_map (header-only; tests only).
#pragma once

#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace signmap::semantic_map::testing {

// A fresh directory under $TMPDIR (or /tmp); "" on failure.
inline std::string MakeTempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern =
      std::string(base != nullptr && *base ? base : "/tmp") + "/semantic_map_XXXXXX";
  const char* made = mkdtemp(pattern.data());
  return made != nullptr ? std::string(made) : std::string();
}

// Removes `dir` and everything below it; errors are ignored.
inline void RemoveTree(const std::string& dir) {
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

}  // namespace signmap::semantic_map::testing
