// Detection stage of `signmap eval ocr`: the engines, every detector on one
// image, and the per-frame detection tallies (paper 000 Table 1).
#include "absl/strings/str_cat.h"
#include "libs/eval/ocr_eval_internal.h"
#include "libs/ocr/detector_registry.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "libs/ocr/patch_lr_detector.h"

namespace signmap::eval::internal {

absl::StatusOr<EvalEngines> CreateEvalEngines(const OcrEvalOptions& options,
                                              std::vector<std::string>* notes) {
  EvalEngines e;
  e.model_dir = ocr::ResolveModelDir(options.model_dir);
  // The service's engine configuration (services/ocr/main.cc defaults): DB at
  // options.db_input_{width,height}_px (480x352 there), PP-OCR the default
  // recognizer, the pipeline's default rectification.
  ocr::EngineSetOptions engine_options;
  engine_options.model_dir = e.model_dir;
  engine_options.detectors = {"db"};
  engine_options.recognizers = {"tesseract", "ppocr"};
  engine_options.detector_registry.db.input_width_px = options.db_input_width_px;
  engine_options.detector_registry.db.input_height_px = options.db_input_height_px;
  engine_options.detector_registry.db.second_look.enabled = options.db_second_look;
  absl::StatusOr<ocr::OcrEngines> engines = ocr::CreateEngines(engine_options);
  if (!engines.ok()) return engines.status();
  if (const auto it = engines->detectors.find("db"); it != engines->detectors.end()) {
    if (const auto* db = dynamic_cast<const ocr::DbDetector*>(it->second.get())) {
      e.db_input_size = db->input_size();
      e.db_config = absl::StrCat(e.db_input_size.width, "x", e.db_input_size.height);
      if (const cv::Size look = db->second_look_input_size(); !look.empty()) {
        absl::StrAppend(&e.db_config, " + second look ", look.width, "x", look.height);
      }
    }
  }
  ocr::PipelineOptions pipeline_options;
  pipeline_options.default_recognizer = "ppocr";
  absl::StatusOr<std::unique_ptr<ocr::OcrPipeline>> pipeline =
      ocr::OcrPipeline::Create(std::move(*engines), pipeline_options);
  if (!pipeline.ok()) return pipeline.status();
  e.pipeline = std::move(*pipeline);

  absl::StatusOr<std::unique_ptr<ocr::TesseractRecognizer>> tess = ocr::TesseractRecognizer::Create();
  if (!tess.ok()) return tess.status();
  e.tesseract = std::move(*tess);
  absl::StatusOr<std::unique_ptr<ocr::PpocrRecognizer>> ppocr = ocr::PpocrRecognizer::Create(e.model_dir);
  if (!ppocr.ok()) return ppocr.status();
  e.ppocr = std::move(*ppocr);

  ocr::DetectorRegistryOptions registry;
  registry.model_dir = e.model_dir;
  for (const std::string& name : options.detectors) {
    if (name == "db") {
      e.detectors.push_back({name, nullptr});  // the pipeline's DB detector
      if (options.db_compare_640x480 &&
          e.db_input_size != cv::Size(640, 480)) {  // the evaluation's former size
        ocr::DetectorRegistryOptions large = registry;
        large.db.input_width_px = 640;
        large.db.input_height_px = 480;
        large.db.second_look.enabled = false;  // the former configuration, as it was
        absl::StatusOr<std::unique_ptr<ocr::TextDetector>> d = ocr::CreateDetector("db", large);
        if (!d.ok()) return d.status();
        e.detectors.push_back({kDbLarge, std::move(*d)});
      }
      continue;
    }
    absl::StatusOr<std::unique_ptr<ocr::TextDetector>> d = ocr::CreateDetector(name, registry);
    if (!d.ok()) return d.status();
    e.detectors.push_back({name, std::move(*d)});
  }
  if (!options.patch_lr_candidate.empty()) {
    absl::StatusOr<std::unique_ptr<ocr::PatchLrDetector>> d =
        ocr::PatchLrDetector::CreateFromFile(options.patch_lr_candidate);
    if (!d.ok()) return d.status();
    e.detectors.push_back({kCandidate, std::move(*d)});
  }
  e.cli = options.tesseract_cli && TesseractCliAvailable();
  if (options.tesseract_cli && !e.cli) {
    notes->push_back("the tesseract command is not installed: CLI baselines skipped");
  }
  return e;
}

std::vector<DetectorOutput> RunDetectors(const EvalEngines& engines, const cv::Mat& bgr,
                                         const std::string& where,
                                         std::vector<std::string>* notes) {
  std::vector<DetectorOutput> outputs;
  for (const NamedDetector& nd : engines.detectors) {
    DetectorOutput out;
    const double cpu0 = ThreadCpuMs();
    if (nd.detector == nullptr) {
      ocr::ReadOptions ro;
      ro.detector = "db";
      absl::StatusOr<ocr::DetectResult> r = engines.pipeline->Detect(bgr, ro);
      if (!r.ok()) {
        if (notes) notes->push_back(absl::StrCat(where, ": db: ", r.status().ToString()));
      } else {
        out.quads = ToQuads(r->regions);
        out.ms = r->timings.detect_ms;
      }
    } else {
      const auto t0 = Clock::now();
      absl::StatusOr<std::vector<ocr::TextRegion>> r;
      try {
        r = nd.detector->Detect(bgr);
      } catch (const cv::Exception& e) {
        r = absl::InternalError(e.what());
      }
      out.ms = MsSince(t0);
      if (!r.ok()) {
        if (notes) notes->push_back(absl::StrCat(where, ": ", nd.name, ": ", r.status().ToString()));
      } else {
        out.quads = ToQuads(*r);
      }
    }
    out.cpu_ms = ThreadCpuMs() - cpu0;
    outputs.push_back(std::move(out));
  }
  return outputs;
}

void TallyDetections(const EvalEngines& engines, const std::vector<DetectorOutput>& outputs,
                     const FrameTruth& truth, const std::string& world, SimTallies* tallies) {
  const float gap = engines.pipeline->options().block_gap_ratio;
  for (size_t k = 0; k < engines.detectors.size() && k < outputs.size(); ++k) {
    const std::string& name = engines.detectors[k].name;
    const DetectorOutput& out = outputs[k];
    tallies->det_cpu[name].push_back(out.cpu_ms);
    const bool plates = name == "doorplate";
    const std::vector<EvalQuad> det = ToEval(out.quads);
    const MatchResult m = MatchDetections(det, plates ? truth.plates : truth.lines,
                                          plates ? truth.plate_dc : truth.line_dc, 0.5);
    tallies->det_all[name].Add(m, out.ms);
    tallies->det_world[name][world].Add(m, out.ms);
    tallies->det_all30[name].Add(MatchDetections(det, plates ? truth.plates : truth.lines,
                                                 plates ? truth.plate_dc : truth.line_dc, 0.3),
                                 out.ms);
    // Plate-level count: the boxes grouped as OcrPipeline::ReadSigns groups
    // its lines into blocks (before recognition drops empty reads).
    std::vector<ocr::Line> lines(out.quads.size());
    for (size_t j = 0; j < out.quads.size(); ++j) lines[j].quad_px = out.quads[j];
    auto& b = tallies->blocks_world[name][world];
    ++b.first;
    b.second += static_cast<long long>(ocr::GroupIntoBlocks(std::move(lines), gap).size());
  }
}

}  // namespace signmap::eval::internal
