// Where the converted OCR models live, and checks that they are there.
//
// The models are fetched and converted at set-up time by scripts/setup.sh
// (tools/ocr_models/fetch_models.sh) into a cache folder outside the source
// tree; nothing downloads at run time. The folder is, in order of
// precedence: an explicit value (a command-line flag, filled in main.cc),
// the environment variable SIGNMAP_MODEL_DIR, or ~/.cache/signmap/models.
//
// Thread safety: the functions read the environment and the file system
// only; safe to call from any thread (as long as nobody calls setenv).
#pragma once

#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::ocr {

// File names written by tools/ocr_models/convert_ppocr.py.
inline constexpr std::string_view kPpocrDetModelFile = "ppocr_det_v4.onnx";
inline constexpr std::string_view kPpocrKeysFile = "ppocr_keys_v1.txt";
inline constexpr std::string_view kModelManifestFile = "manifest.txt";
// Recognizer widths converted by default (fetch_models.sh) and loaded by
// default (PpocrRecognizerOptions). A crop goes to the narrowest network that
// holds it resized to 48 px height, so names and mid-length lines use the
// 192 and 240 px networks (they went to 320 before). None is narrower than
// 160: on a 96-128 px canvas (little grey padding after the crop) short
// blurred room numbers lost their first digit ("59" for 519, "29" for 529)
// and hotel5 frames read exactly fell to 98.3 % on 2 of 6 seeds
// (docs/ocr-service.md, 2026-12-14).
inline constexpr int kPpocrDefaultRecWidths[] = {160, 192, 240, 320, 480, 640};
inline std::vector<int> PpocrDefaultRecWidths() {
  return {std::begin(kPpocrDefaultRecWidths), std::end(kPpocrDefaultRecWidths)};
}

// "ppocr_rec_v4_w<width>.onnx": the recognizer for 48 x width crops.
std::string PpocrRecModelFile(int width_px);

// The environment variable naming the model folder.
inline constexpr char kModelDirEnv[] = "SIGNMAP_MODEL_DIR";

// The model folder: `flag_value` when non-empty, else $SIGNMAP_MODEL_DIR
// when set and non-empty, else $HOME/.cache/signmap/models (or
// ./.cache/signmap/models without HOME). Not checked for existence.
std::string ResolveModelDir(std::string_view flag_value = {});

// `dir`/`name`, without a doubled separator.
std::string JoinModelPath(std::string_view dir, std::string_view name);

// OK when `path` is a readable regular file; otherwise NOT_FOUND with a
// message naming the file and telling the user to run scripts/setup.sh.
absl::Status CheckModelFile(const std::string& path);

// CheckModelFile for every name in `file_names` inside `dir`; reports all
// missing files at once (NOT_FOUND), or OK.
absl::Status ValidateModelDir(std::string_view dir, const std::vector<std::string>& file_names);

// The files the PP-OCR engines need: detector, keys, and one recognizer per
// width in `rec_widths_px`.
std::vector<std::string> PpocrModelFiles(const std::vector<int>& rec_widths_px);

}  // namespace signmap::ocr
