#include "libs/ocr/ocr_engines.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "libs/ocr/model_paths.h"

namespace signmap::ocr {
namespace {

absl::Status Prefixed(std::string_view what, const absl::Status& s) {
  return absl::Status(s.code(), absl::StrCat(std::string(what), ": ", s.message()));
}

}  // namespace

std::vector<std::string> KnownDetectorNames() { return DetectorNames(); }

std::vector<std::string> KnownRecognizerNames() { return {"ppocr", "tesseract"}; }

absl::StatusOr<std::unique_ptr<TextDetector>> CreateDetectorByName(
    const std::string& name, const EngineSetOptions& options) {
  DetectorRegistryOptions registry = options.detector_registry;
  if (!options.model_dir.empty()) registry.model_dir = options.model_dir;
  return CreateDetector(name, registry);
}

absl::StatusOr<std::unique_ptr<TextRecognizer>> CreateRecognizerByName(
    const std::string& name, const EngineSetOptions& options) {
  if (name == "tesseract") {
    auto t = TesseractRecognizer::Create(options.tesseract);
    if (!t.ok()) return t.status();
    return std::unique_ptr<TextRecognizer>(std::move(*t));
  }
  if (name == "ppocr") {
    auto p = PpocrRecognizer::Create(options.model_dir, options.ppocr);
    if (!p.ok()) return p.status();
    return std::unique_ptr<TextRecognizer>(std::move(*p));
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown recognizer \"", name, "\"; known: ",
                                                 absl::StrJoin(KnownRecognizerNames(), ", ")));
}

absl::StatusOr<OcrEngines> CreateEngines(const EngineSetOptions& options) {
  OcrEngines engines;
  for (const std::string& name : options.detectors) {
    auto d = CreateDetectorByName(name, options);
    if (!d.ok()) return Prefixed(absl::StrCat("detector ", name), d.status());
    engines.detectors[name] = std::move(*d);
  }
  for (const std::string& name : options.recognizers) {
    auto r = CreateRecognizerByName(name, options);
    if (!r.ok()) return Prefixed(absl::StrCat("recognizer ", name), r.status());
    engines.recognizers[name] = std::move(*r);
  }
  return engines;
}

}  // namespace signmap::ocr
