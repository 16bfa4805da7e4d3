// Writing the simulator's text outputs (ground-truth files, the recorder's
// data-set files): the exact bytes, no temporary file.
#pragma once

#include <fstream>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace signmap::sim {

// Writes `text` to `path` (created or truncated). PERMISSION_DENIED when it
// cannot be opened, DATA_LOSS when writing or closing fails; both name the path.
inline absl::Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  out << text;
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat("error writing ", path));
  return absl::OkStatus();
}

}  // namespace signmap::sim
