#include "libs/vslam/keyframe_bow.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "libs/bow/vocabulary_io.h"
#include "libs/vslam/vocabulary_lookup.h"

namespace signmap::vslam {

namespace {

// The source tree this file was compiled from (libs/vslam/CMakeLists.txt);
// empty when built without the definition.
#ifdef SIGNMAP_VSLAM_SOURCE_DIR
constexpr char kCompiledSourceDir[] = SIGNMAP_VSLAM_SOURCE_DIR;
#else
constexpr char kCompiledSourceDir[] = "";
#endif

// The folder of the running executable ("" when /proc/self/exe is unreadable).
std::string ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

}  // namespace

std::vector<std::string> SimVocabularyCandidates() {
  std::vector<std::string> paths;
  auto add = [&](const std::string& dir) {
    if (dir.empty()) return;
    std::string p = absl::StrCat(dir, "/", kSimVocabularyRelPath);
    if (std::find(paths.begin(), paths.end(), p) == paths.end()) paths.push_back(std::move(p));
  };
  if (const char* env = std::getenv("SIGNMAP_SOURCE_DIR"); env != nullptr) add(env);
  add(kCompiledSourceDir);
  // A build folder inside the source tree (build/bin/x, build/tests/x): up to
  // three levels above the executable.
  std::filesystem::path dir = ExecutableDir();
  for (int up = 1; up <= 3 && !dir.empty() && dir.has_parent_path() && dir != dir.root_path();
       ++up) {
    dir = dir.parent_path();
    add(dir.string());
  }
  return paths;
}

absl::StatusOr<std::string> SimVocabularyPath(const std::string& source_dir) {
  if (!source_dir.empty()) return absl::StrCat(source_dir, "/", kSimVocabularyRelPath);
  const std::vector<std::string> candidates = SimVocabularyCandidates();
  for (const std::string& p : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  return absl::NotFoundError(absl::StrCat(
      "simulator vocabulary ", kSimVocabularyRelPath, " not found; tried: ",
      candidates.empty() ? std::string("(no candidate)") : absl::StrJoin(candidates, ", "),
      " (set SIGNMAP_SOURCE_DIR to the source tree, or pass a vocabulary path)"));
}

absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> LoadVocabularyFile(const std::string& path) {
  if (path.empty()) return absl::InvalidArgumentError("vocabulary_path: empty");
  const bool dbow3 = absl::EndsWith(path, ".yml") || absl::EndsWith(path, ".yml.gz") ||
                     absl::EndsWith(path, ".yaml") || absl::EndsWith(path, ".xml") ||
                     absl::EndsWith(path, ".xml.gz");
  absl::StatusOr<bow::Vocabulary> voc =
      dbow3 ? bow::LoadDbow3Vocabulary(path) : bow::LoadVocabulary(path);
  if (!voc.ok()) return voc.status();
  return std::make_shared<const bow::Vocabulary>(*std::move(voc));
}

int DirectIndexLevel(const bow::Vocabulary& vocabulary, int levels_up) {
  return std::max(1, vocabulary.L() - std::max(0, levels_up));
}

absl::Status ComputeFrameBow(const bow::Vocabulary& vocabulary, int direct_index_level,
                             Frame* frame) {
  frame->bow.clear();
  frame->bow_features.clear();
  if (frame->descriptors.empty()) return absl::OkStatus();
  absl::StatusOr<bow::BowTransform> t =
      vocabulary.TransformWithDirectIndex(frame->descriptors, direct_index_level);
  if (!t.ok()) return t.status();
  frame->bow = std::move(t->bow);
  frame->bow_features = std::move(t->features);
  return absl::OkStatus();
}

}  // namespace signmap::vslam
