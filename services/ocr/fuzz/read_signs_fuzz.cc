// Fuzz target for the ocr-service's decode-and-read path: the bytes become a
// ReadSignsRequest (or RecognizeTextRequest) that goes through the real
// adapter — proto validation, image decoding with caps, option checks, the
// engine pool, detection and Tesseract — exactly as a gRPC call would,
// minus the transport.
//
// Input layout: byte 0 selects variants (bits 0-2: Image.encoding 0..4,
// bit 3: digits_only, bit 4: set a region of interest, bit 5: call
// RecognizeText with one region instead of ReadSigns); bytes 1-4 are two
// little-endian uint16 (raw width/height, also the roi/region size); the rest
// is Image.content. Any status is fine; a crash, hang or sanitizer report is
// a bug.
//
// Engines: the "morph" detector (no model file, fast) and Tesseract, one
// worker. SIGNMAP_FUZZ_DETECTOR=db uses the DB network instead (needs the
// models; ~100 ms per decodable input).
//
// Built without libFuzzer (SIGNMAP_FUZZ_REPLAY_MAIN), main() replays every
// file of the directories (or files) given on the command line, as CI does
// with fuzz/corpus. With libFuzzer see docs/ocr-service.md.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "libs/ocr/engine_pool.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "services/ocr/ocr_service.h"

namespace {

using signmap::ocr_service::CallInfo;
using signmap::ocr_service::OcrServiceImpl;

struct Fixture {
  std::unique_ptr<signmap::ocr::EnginePool> pool;
  std::unique_ptr<OcrServiceImpl> service;
};

Fixture* GetFixture() {
  static Fixture* fixture = [] {
    namespace ocr = signmap::ocr;
    const char* det = std::getenv("SIGNMAP_FUZZ_DETECTOR");
    const std::string detector = det != nullptr && *det != '\0' ? det : "morph";
    ocr::EngineSetOptions engines;
    engines.model_dir = ocr::ResolveModelDir();
    engines.detectors = {detector};
    engines.recognizers = {"tesseract"};
    ocr::PipelineOptions pipeline;
    pipeline.default_detector = detector;
    pipeline.max_regions = 8;  // bound the time per input
    ocr::EnginePoolOptions pool_options;
    pool_options.workers = 1;
    pool_options.queue_capacity = 1;
    auto pool = ocr::EnginePool::Create(
        pool_options, [&](int) -> absl::StatusOr<std::unique_ptr<ocr::OcrPipeline>> {
          auto e = ocr::CreateEngines(engines);
          if (!e.ok()) return e.status();
          return ocr::OcrPipeline::Create(std::move(*e), pipeline);
        });
    if (!pool.ok()) {
      std::fprintf(stderr, "read_signs_fuzz: cannot load engines: %s\n",
                   pool.status().ToString().c_str());
      std::abort();
    }
    auto* f = new Fixture;
    f->pool = std::move(*pool);
    signmap::ocr_service::OcrServiceOptions options;
    options.decode.max_pixels = 4'000'000;  // keep single inputs fast
    f->service = std::make_unique<OcrServiceImpl>(f->pool.get(), options);
    return f;
  }();
  return fixture;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  Fixture* f = GetFixture();
  const uint8_t mode = data[0];
  const uint32_t w = data[1] | (data[2] << 8);
  const uint32_t h = data[3] | (data[4] << 8);
  signmap::v1::Image image;
  image.set_content(reinterpret_cast<const char*>(data + 5), size - 5);
  image.set_encoding(static_cast<signmap::v1::PixelEncoding>(mode & 7));  // 5..7 = unknown
  image.set_width_px(w);
  image.set_height_px(h);
  signmap::v1::ReadOptions options;
  options.set_digits_only((mode & 8) != 0);
  if ((mode & 16) != 0) {
    options.mutable_roi()->set_x_px(w / 4);
    options.mutable_roi()->set_y_px(h / 4);
    options.mutable_roi()->set_width_px(w / 2);
    options.mutable_roi()->set_height_px(h / 2);
  }
  CallInfo call;
  call.deadline = absl::Now() + absl::Seconds(20);
  if ((mode & 32) != 0) {
    signmap::v1::RecognizeTextRequest request;
    *request.mutable_image() = image;
    *request.mutable_options() = options;
    auto* quad = request.add_regions();
    const float x0 = static_cast<float>(w % 97), y0 = static_cast<float>(h % 89);
    for (const auto& [x, y] : {std::pair<float, float>{x0, y0}, {x0 + w, y0}, {x0 + w, y0 + h},
                               {x0, y0 + h}}) {
      auto* v = quad->add_vertices();
      v->set_x_px(x);
      v->set_y_px(y);
    }
    signmap::v1::RecognizeTextResponse response;
    f->service->RecognizeTextCall(request, call, &response).IgnoreError();
  } else {
    signmap::v1::ReadSignsRequest request;
    *request.mutable_image() = image;
    *request.mutable_options() = options;
    signmap::v1::ReadSignsResponse response;
    f->service->ReadSignsCall(request, call, &response).IgnoreError();
  }
  return 0;
}

#ifdef SIGNMAP_FUZZ_REPLAY_MAIN
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path p(argv[i]);
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else {
      files.push_back(p);
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  for (const fs::path& p : files) {
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("read_signs_fuzz: replayed %zu inputs without a crash\n", files.size());
  return 0;
}
#endif
