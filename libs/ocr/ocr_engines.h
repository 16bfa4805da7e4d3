// Creating OCR engines by the names requests use, for OcrPipeline /
// EnginePool: one call builds one worker's complete engine set.
//
// Detector names: those of the detector registry (detector_registry.h:
// "morph", "mser", "mser_nms", "patch_lr", "doorplate", "db").
// Recognizer names: "tesseract" (TesseractRecognizer), "ppocr" (PP-OCRv4
// CTC, PpocrRecognizer).
//
// Thread safety: free functions; each call creates new engines.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/detector_registry.h"
#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/tesseract_recognizer.h"

namespace signmap::ocr {

struct EngineSetOptions {
  // Converted PP-OCR models (ResolveModelDir()); also used for "db" (it
  // overrides detector_registry.model_dir).
  std::string model_dir;
  // Engines to load, by request name. Every worker loads all of them (once).
  std::vector<std::string> detectors = {"db"};
  std::vector<std::string> recognizers = {"tesseract", "ppocr"};
  DetectorRegistryOptions detector_registry;
  PpocrRecognizerOptions ppocr;
  TesseractRecognizerOptions tesseract;
};

// Names CreateDetectorByName / CreateRecognizerByName accept.
std::vector<std::string> KnownDetectorNames();
std::vector<std::string> KnownRecognizerNames();

// Errors: INVALID_ARGUMENT for an unknown name (listing the known ones);
// the engine's Create() error otherwise (NOT_FOUND for a missing model file,
// with the hint to run scripts/setup.sh).
absl::StatusOr<std::unique_ptr<TextDetector>> CreateDetectorByName(
    const std::string& name, const EngineSetOptions& options);
absl::StatusOr<std::unique_ptr<TextRecognizer>> CreateRecognizerByName(
    const std::string& name, const EngineSetOptions& options);

// All engines in `options`. Errors as above, prefixed with the engine name.
absl::StatusOr<OcrEngines> CreateEngines(const EngineSetOptions& options);

}  // namespace signmap::ocr
