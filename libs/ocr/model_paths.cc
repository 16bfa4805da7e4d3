#include "libs/ocr/model_paths.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace signmap::ocr {
namespace {

constexpr char kSetupHint[] =
    "run scripts/setup.sh (it fetches and converts the PP-OCR models into $SIGNMAP_MODEL_DIR, "
    "default ~/.cache/signmap/models), or point SIGNMAP_MODEL_DIR / the model-dir flag at a "
    "folder holding them";

bool IsReadableFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), R_OK) == 0;
}

}  // namespace

std::string PpocrRecModelFile(int width_px) {
  return absl::StrCat("ppocr_rec_v4_w", width_px, ".onnx");
}

std::string ResolveModelDir(std::string_view flag_value) {
  if (!flag_value.empty()) return std::string(flag_value);
  if (const char* env = std::getenv(kModelDirEnv); env != nullptr && *env != '\0') return env;
  const char* home = std::getenv("HOME");
  return JoinModelPath(home != nullptr && *home != '\0' ? home : ".", ".cache/signmap/models");
}

std::string JoinModelPath(std::string_view dir, std::string_view name) {
  if (dir.empty()) return std::string(name);
  std::string path(dir);
  if (path.back() != '/') path += '/';
  path.append(name.data(), name.size());
  return path;
}

absl::Status CheckModelFile(const std::string& path) {
  if (IsReadableFile(path)) return absl::OkStatus();
  return absl::NotFoundError(
      absl::StrCat("OCR model file not found or unreadable: ", path, "; ", kSetupHint));
}

absl::Status ValidateModelDir(std::string_view dir, const std::vector<std::string>& file_names) {
  std::vector<std::string> missing;
  for (const std::string& name : file_names) {
    const std::string path = JoinModelPath(dir, name);
    if (!IsReadableFile(path)) missing.push_back(path);
  }
  if (missing.empty()) return absl::OkStatus();
  return absl::NotFoundError(absl::StrCat(
      "OCR model files not found or unreadable: ", absl::StrJoin(missing, ", "), "; ", kSetupHint));
}

std::vector<std::string> PpocrModelFiles(const std::vector<int>& rec_widths_px) {
  std::vector<std::string> files = {std::string(kPpocrDetModelFile), std::string(kPpocrKeysFile)};
  for (int w : rec_widths_px) files.push_back(PpocrRecModelFile(w));
  return files;
}

}  // namespace signmap::ocr
