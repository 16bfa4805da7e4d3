// Latency pass of `signmap eval ocr`: the ocr-service's read alone, frame
// after frame, as a worker of the service runs it (issue 3's latency goal).
//
// The frame loop (ocr_eval_frames.cc) interleaves the service's read with
// Tesseract's nine binarizations, the true-crop reads and the other
// detectors, and times DB and recognition as separate calls. Here nothing
// else runs between two reads: each frame is rendered (not timed),
// JPEG-encoded at quality 85 as a robot sends it (not timed), then decoded
// and read by OcrPipeline::ReadSigns with the service's options (DB
// detector, PP-OCRv4, digits-only on room-number plates) — the work of one
// ReadSigns call on a worker, without the gRPC transport.
#include <opencv2/imgcodecs.hpp>

#include "libs/eval/ocr_eval_internal.h"
#include "libs/ocr/image_decode.h"

namespace signmap::eval::internal {

absl::Status RunServiceReadPass(const EvalEngines& engines, const DoorFrameGenerator& gen,
                                const Logger& log, SimTallies* tallies) {
  log("service read alone: ", gen.size(), " frames (JPEG q85, DB + PP-OCRv4)");
  const std::vector<int> jpeg_params = {cv::IMWRITE_JPEG_QUALITY, 85};
  for (int i = 0; i < gen.size(); ++i) {
    absl::StatusOr<DoorFrame> frame = gen.Render(i);
    if (!frame.ok()) return frame.status();
    const DoorFrame& f = *frame;
    const TextTruth& target = f.Target();
    const bool room_mode = IsRoomNumberTarget(target);
    std::vector<uchar> jpeg;
    if (!cv::imencode(".jpg", f.bgr, jpeg, jpeg_params)) {
      return absl::InternalError(absl::StrCat("frame ", i, ": JPEG encoding failed"));
    }
    ocr::ReadOptions ro;
    ro.detector = "db";
    ro.recognizer = "ppocr";
    ro.digits_only = room_mode;

    const auto t0 = Clock::now();
    const double cpu0 = ThreadCpuMs();
    ocr::ImageInput input;
    input.content = std::string_view(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
    absl::StatusOr<cv::Mat> bgr = ocr::DecodeImage(input);
    if (!bgr.ok()) return bgr.status();
    absl::StatusOr<ocr::ReadResult> read = engines.pipeline->ReadSigns(*bgr, ro);
    const double cpu = ThreadCpuMs() - cpu0;
    const double wall = MsSince(t0);
    if (!read.ok()) return read.status();

    const std::string world_key = absl::StrCat("service_read_", f.spec.world);
    for (const std::string& key : {std::string("service_read"), world_key}) {
      tallies->stage_ms[key].push_back(wall);
      tallies->stage_cpu[key].push_back(cpu);
    }
    if (room_mode && f.spec.world == "hotel5") {
      // The frame's reading, as in Table 2: its most confident non-empty line.
      const ocr::Line* best = nullptr;
      for (const ocr::Block& b : read->blocks) {
        for (const ocr::Line& l : b.lines) {
          if (CollapseWhitespace(l.text).empty()) continue;
          if (best == nullptr || l.confidence > best->confidence) best = &l;
        }
      }
      ++tallies->service_read_hotel5.first;
      tallies->service_read_hotel5.second +=
          best != nullptr && CollapseWhitespace(best->text) == target.lines[0];
    }
  }
  return absl::OkStatus();
}

}  // namespace signmap::eval::internal
