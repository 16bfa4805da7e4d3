// signmap-ocr-service — serves signmap.v1.OcrService for a robot fleet,
// GPU-free: a pool of OCR engines loaded once, a bounded queue.
//
//   signmap-ocr-service --listen_address 0.0.0.0:50052 --workers 2
//
// Every flag has an environment mirror (SIGNMAP_WORKERS, SIGNMAP_MODEL_DIR,
// ...; see --help). The PP-OCR models come from scripts/setup.sh (cached in
// $SIGNMAP_MODEL_DIR, default ~/.cache/signmap/models); the service refuses
// to start, naming the file, when a configured model is missing.
//
// OMP_THREAD_LIMIT: Tesseract's OpenMP threads fight OpenCV's and make a
// line ~10x slower, and libgomp reads the variable only when the process
// starts. So when it is unset, main() sets OMP_THREAD_LIMIT=1 and re-executes
// itself (/proc/self/exe) once; set it yourself to choose another value.
// OpenCV's own thread count is process-wide (cv::setNumThreads,
// --opencv_threads, default 1): parallelism comes from the workers.
//
// SIGTERM/SIGINT shut down gracefully. Exit codes: 0 after a clean shutdown,
// 1 for bad flags, 2 when a model or engine cannot be loaded, 3 when the
// server cannot start.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "libs/ocr/engine_pool.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "services/ocr/ocr_service.h"
#include "services/runtime/flags.h"
#include "services/runtime/json_logger.h"
#include "services/runtime/serve.h"
#include "services/runtime/server_options.h"
#include "services/runtime/service_host.h"

namespace {

std::vector<std::string> SplitList(const std::string& csv) {
  return absl::StrSplit(csv, ',', absl::SkipWhitespace());
}

// See the file comment. Returns only when no re-exec happened.
void EnsureOmpThreadLimit(char** argv) {
  if (std::getenv("OMP_THREAD_LIMIT") != nullptr) return;
  ::setenv("OMP_THREAD_LIMIT", "1", 1);
  ::execv("/proc/self/exe", argv);
  // execv failed (no /proc): go on; Tesseract is then slower.
  std::fprintf(stderr,
               "signmap-ocr-service: could not re-exec with OMP_THREAD_LIMIT=1; set it before "
               "starting the service for full speed\n");
}

}  // namespace

int main(int argc, char** argv) {
  EnsureOmpThreadLimit(argv);
  namespace rt = signmap::runtime;
  namespace ocr = signmap::ocr;
  namespace svc = signmap::ocr_service;

  rt::ServerOptions server;
  server.listen_address = "0.0.0.0:50052";
  ocr::EnginePoolOptions pool_options;
  ocr::PipelineOptions pipeline_options;
  ocr::EngineSetOptions engine_options;
  svc::OcrServiceOptions service_options;
  // Defaults measured by bench/ocr_fleet_bench on hotel5 door-area frames, one
  // core: PP-OCR at a 480x352 DB input read every room number (300/300) at
  // ~112-126 ms CPU per frame; Tesseract read 0.81 (480x352) / 0.86 (640x480);
  // 640x480 costs ~168-173 ms with PP-OCR, and 320x256 read 0.93. The DB
  // detector's second look (on by default, DbSecondLookOptions) finds the
  // far plates the 480x352 input misses (signmap eval ocr, issue 3).
  pipeline_options.default_recognizer = "ppocr";
  engine_options.detector_registry.db.input_width_px = 480;
  engine_options.detector_registry.db.input_height_px = 352;
  std::string model_dir;
  std::string detectors = absl::StrJoin(ocr::KnownDetectorNames(), ",");
  std::string recognizers = "tesseract,ppocr";
  std::string port_file;
  int opencv_threads = 1;
  int64_t max_call_ms = absl::ToInt64Milliseconds(service_options.max_call_duration);
  double early_accept = engine_options.tesseract.early_accept_confidence;

  rt::FlagSet flags("signmap-ocr-service",
                    "Reads doorplates and signs in camera images for a robot fleet (GPU-free).");
  rt::RegisterServerFlags(&flags, &server);
  flags.AddInt("workers", &pool_options.workers,
               "Worker threads, each with its own engines (one per core).");
  flags.AddInt("queue_capacity", &pool_options.queue_capacity,
               "Requests that may wait for a worker; beyond that RESOURCE_EXHAUSTED.");
  flags.AddString("model_dir", &model_dir,
                  "Converted PP-OCR models (empty = ~/.cache/signmap/models); see scripts/setup.sh.");
  flags.AddString("detectors", &detectors, "Comma-separated detectors to load in every worker.");
  flags.AddString("recognizers", &recognizers,
                  "Comma-separated recognizers to load in every worker (tesseract, ppocr).");
  flags.AddString("default_detector", &pipeline_options.default_detector,
                  "Detector used when a request names none.");
  flags.AddString("default_recognizer", &pipeline_options.default_recognizer,
                  "Recognizer used when a request names none.");
  flags.AddString("tessdata_dir", &engine_options.tesseract.tessdata_dir,
                  "Tesseract data folder (empty = $TESSDATA_PREFIX or Debian's default).");
  flags.AddDouble("tesseract_early_accept", &early_accept,
                  "Stop trying binarizations once one reads with this confidence [0, 1].");
  flags.AddInt("db_input_width_px", &engine_options.detector_registry.db.input_width_px,
               "DB detector network input width [px] (multiple of 32).");
  flags.AddInt("db_input_height_px", &engine_options.detector_registry.db.input_height_px,
               "DB detector network input height [px] (multiple of 32).");
  flags.AddBool("db_second_look", &engine_options.detector_registry.db.second_look.enabled,
                "DB: look again, upscaled, where a doorplate candidate or weak text evidence "
                "gave no box (small plates at the 480x352 input).");
  flags.AddInt("max_regions", &pipeline_options.max_regions,
               "Most detected lines recognized per image (highest scores first).");
  flags.AddInt64("max_image_pixels", &service_options.decode.max_pixels,
                 "Largest accepted image [pixels].");
  flags.AddInt64("max_image_bytes", &service_options.decode.max_bytes,
                 "Largest accepted image content [bytes].");
  flags.AddInt("max_batch_size", &service_options.max_batch_size,
               "Most images per BatchReadSigns call.");
  flags.AddInt("max_stream_in_flight", &service_options.max_stream_in_flight,
               "Most frames of one StreamReadSigns stream pending at once (flow control).");
  flags.AddInt64("max_call_ms", &max_call_ms, "Upper bound on any call's duration [ms].");
  flags.AddInt("opencv_threads", &opencv_threads,
               "OpenCV threads per call (process-wide; 1 = parallelism from workers only).");
  flags.AddString("port_file", &port_file, "If set, the bound gRPC port is written here.");
  if (std::optional<int> exit_code =
          rt::ParseCommandLine(&flags, "signmap-ocr-service", argc, argv)) {
    return *exit_code;
  }

  rt::JsonLogger log("ocr");
  engine_options.model_dir = ocr::ResolveModelDir(model_dir);
  engine_options.detectors = SplitList(detectors);
  engine_options.recognizers = SplitList(recognizers);
  engine_options.tesseract.early_accept_confidence = static_cast<float>(early_accept);
  service_options.max_call_duration = absl::Milliseconds(max_call_ms);
  for (const absl::Status& s : {pool_options.Validate(), pipeline_options.Validate(),
                                service_options.Validate(),
                                engine_options.tesseract.Validate()}) {
    if (!s.ok()) {
      log.Error("invalid options", {{"error", std::string(s.message())}});
      return 1;
    }
  }
  cv::setNumThreads(opencv_threads);

  const auto t0 = absl::Now();
  auto pool = ocr::EnginePool::Create(
      pool_options, [&](int) -> absl::StatusOr<std::unique_ptr<ocr::OcrPipeline>> {
        auto engines = ocr::CreateEngines(engine_options);
        if (!engines.ok()) return engines.status();
        return ocr::OcrPipeline::Create(std::move(*engines), pipeline_options);
      });
  if (!pool.ok()) {
    log.Error("cannot load the OCR engines (a configured model is missing or broken)",
              {{"model_dir", engine_options.model_dir},
               {"detectors", detectors},
               {"recognizers", recognizers},
               {"error", pool.status().ToString()}});
    return 2;
  }
  log.Info("engines loaded",
           {{"workers", absl::StrCat(pool_options.workers)},
            {"detectors", detectors},
            {"recognizers", recognizers},
            {"model_dir", engine_options.model_dir},
            {"load_ms", absl::StrCat(absl::ToInt64Milliseconds(absl::Now() - t0))},
            {"omp_thread_limit", std::getenv("OMP_THREAD_LIMIT") ? std::getenv("OMP_THREAD_LIMIT")
                                                                  : "unset"}});

  svc::OcrServiceImpl service(pool->get(), service_options);
  rt::ServiceHost host(server, &log);
  host.AddService(&service, signmap::v1::OcrService::service_full_name());
  const int exit_code = rt::ServeUntilSignal(&host, port_file, &log);
  (*pool)->Shutdown();
  return exit_code;
}
