#include "libs/vslam/keyframe_bow.h"

#include <algorithm>
#include <cstdlib>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "libs/bow/vocabulary_io.h"

namespace signmap::vslam {

absl::StatusOr<std::string> SimVocabularyPath(const std::string& source_dir) {
  std::string dir = source_dir;
  if (dir.empty()) {
    const char* env = std::getenv("SIGNMAP_SOURCE_DIR");
    if (env == nullptr || *env == '\0')
      return absl::NotFoundError("SIGNMAP_SOURCE_DIR is not set (needed to find the vocabulary)");
    dir = env;
  }
  return absl::StrCat(dir, "/", kSimVocabularyRelPath);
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
