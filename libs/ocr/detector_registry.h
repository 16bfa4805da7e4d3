// Text detectors by name, for per-request selection in the ocr-service and
// for the evaluation (DESIGN.md "Text detection": all selectable and
// comparable).
//
//   "morph"      MorphDetector (morph_detector.h)        paper 000 Table 1
//   "mser"       MserDetector                            paper 000 Table 1
//   "mser_nms"   MserDetector with options.nms = true    paper 000 Table 1
//   "patch_lr"   PatchLrDetector (patch_lr_detector.h)   paper 001 §IV-B
//   "doorplate"  DoorplateDetector (plates, not lines)   paper 003 §4.1
//   "db"         DbDetector, PP-OCRv4 (db_detector.h)    needs the model dir
//
// Create detectors once per worker (db loads a network), never per request.
// Thread safety: free functions without shared state.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/ocr/db_detector.h"
#include "libs/ocr/doorplate_detector.h"
#include "libs/ocr/morph_detector.h"
#include "libs/ocr/mser_detector.h"
#include "libs/ocr/patch_lr_detector.h"
#include "libs/ocr/text_detector.h"

namespace signmap::ocr {

struct DetectorRegistryOptions {
  // Folder of the converted models, for "db" (see model_paths.h); empty =
  // ResolveModelDir() ($SIGNMAP_MODEL_DIR or ~/.cache/signmap/models).
  std::string model_dir;
  // Weights file for "patch_lr"; empty = the weights shipped with signmap
  // (libs/ocr/models/patch_lr_v1.txt, compiled in).
  std::string patch_lr_weights_path;
  MorphDetectorOptions morph;
  // For "mser" and "mser_nms" (the name decides mser.nms).
  MserDetectorOptions mser;
  PatchLrDetectorOptions patch_lr;
  DoorplateDetectorOptions doorplate;
  DbDetectorOptions db;
};

// The names CreateDetector accepts, in the order of the table above.
const std::vector<std::string>& DetectorNames();

// Creates the detector called `name`.
// Errors: INVALID_ARGUMENT naming the field "detector" (and listing the
// valid names) for an unknown name; the detector's own errors otherwise
// (INVALID_ARGUMENT for bad options, NOT_FOUND for a missing model or
// weights file, FAILED_PRECONDITION for an unloadable model).
absl::StatusOr<std::unique_ptr<TextDetector>> CreateDetector(
    std::string_view name, const DetectorRegistryOptions& options = {});

}  // namespace signmap::ocr
