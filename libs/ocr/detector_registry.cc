#include "libs/ocr/detector_registry.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/model_paths.h"

namespace signmap::ocr {
namespace {

// StatusOr<unique_ptr<Derived>> → StatusOr<unique_ptr<TextDetector>>.
template <typename T>
absl::StatusOr<std::unique_ptr<TextDetector>> Upcast(absl::StatusOr<std::unique_ptr<T>> d) {
  if (!d.ok()) return d.status();
  return std::unique_ptr<TextDetector>(std::move(d).value());
}

}  // namespace

const std::vector<std::string>& DetectorNames() {
  static const std::vector<std::string>* const kNames =
      new std::vector<std::string>{"morph", "mser", "mser_nms", "patch_lr", "doorplate", "db"};
  return *kNames;
}

absl::StatusOr<std::unique_ptr<TextDetector>> CreateDetector(
    std::string_view name, const DetectorRegistryOptions& options) {
  if (name == "morph") return Upcast(MorphDetector::Create(options.morph));
  if (name == "mser" || name == "mser_nms") {
    MserDetectorOptions mser = options.mser;
    mser.nms = name == "mser_nms";
    return Upcast(MserDetector::Create(mser));
  }
  if (name == "patch_lr") {
    return Upcast(PatchLrDetector::CreateFromFile(options.patch_lr_weights_path, options.patch_lr));
  }
  if (name == "doorplate") return Upcast(DoorplateDetector::Create(options.doorplate));
  if (name == "db") {
    return Upcast(DbDetector::Create(
        JoinModelPath(ResolveModelDir(options.model_dir), kPpocrDetModelFile), options.db));
  }
  return absl::InvalidArgumentError(absl::StrCat("detector: unknown text detector \"",
                                                 std::string(name), "\"; expected one of ",
                                                 absl::StrJoin(DetectorNames(), ", ")));
}

}  // namespace signmap::ocr
