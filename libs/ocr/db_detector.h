// DbDetector: the PP-OCRv4 DB ("Differentiable Binarization") text detector
// run through OpenCV dnn, with signmap's own post-processing.
//
// The network (ppocr_det_v4.onnx from tools/ocr_models/convert_ppocr.py)
// maps a frame to a per-pixel text probability. The frame is scaled to fit
// the network input (aspect ratio kept, the rest padded), the probability
// map is binarized, each connected region becomes a rotated rectangle,
// regions with a low mean probability are dropped and the rest are grown
// ("unclipped") back to the full text extent, because DB is trained on
// shrunk text kernels. Parameters follow PaddleOCR's defaults
// (shared/notes/ocr-models.md).
//
// Cost on one core (ocr_dnn_bench, 2.1 GHz): ~140 ms per frame at 640x480,
// ~70 ms at 480x352, ~35 ms at 320x256 (recall drops at the small sizes);
// loading with warm-up ~0.4 s. Create once per worker, never per request.
// OpenCV dnn uses cv::getNumThreads() threads; the service sets that
// (cv::setNumThreads) in main.cc, not this library.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <opencv2/dnn.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "libs/ocr/text_detector.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr {

// Turning a DB probability map into text quads.
struct DbPostProcessOptions {
  // A pixel is text when its probability exceeds this (PaddleOCR: 0.3).
  float binary_threshold = 0.3f;  // (0, 1)
  // A region is kept when the mean probability inside it is at least this
  // (PaddleOCR: 0.6). This is TextRegion::score.
  float box_score_threshold = 0.6f;  // [0, 1]
  // Growth of each region: every side moves out by area·ratio/perimeter of
  // its rectangle (the inverse of DB's training-time shrink; PaddleOCR 1.5,
  // signmap 1.6, which leaves a little room around the glyphs).
  float unclip_ratio = 1.6f;  // > 0
  // Regions whose shorter side is below this many map pixels are noise
  // (checked before unclipping; after it, the limit is min_side_px + 2).
  float min_side_px = 3.0f;  // >= 0
  // At most this many connected regions are examined (largest first).
  int max_candidates = 1000;  // > 0

  absl::Status Validate() const;
};

// The DB post-processing on its own (testable without a model).
//   probability_map: CV_32FC1, values in [0, 1].
// Returns quads in map pixels (TextRegion order: top-left, top-right,
// bottom-right, bottom-left), clamped to the map, sorted top to bottom then
// left to right. Errors: INVALID_ARGUMENT for a wrong map type or options.
absl::StatusOr<std::vector<TextRegion>> DbPostProcess(const cv::Mat& probability_map,
                                                      const DbPostProcessOptions& options);

struct DbDetectorOptions {
  // Network input size in pixels. Both must be multiples of 32 (the DB
  // network downsamples 32x); Create() rounds them to the nearest multiple of
  // 32 (at least 32). Frames of any size are scaled to fit, keeping their
  // aspect ratio. 640x480 finds doorplate text at corridor distances; smaller
  // sizes trade recall for time (see the file comment).
  int input_width_px = 640;
  int input_height_px = 480;
  DbPostProcessOptions post_process;
  // Frames with a side longer than this are rejected (INVALID_ARGUMENT).
  int max_frame_side_px = 8192;  // > 0
  // Run one inference on a blank frame in Create(), so that the first
  // request does not pay OpenCV's lazy layer initialisation (~1 s).
  bool warm_up = true;

  absl::Status Validate() const;
};

// Thread safety: Detect() may be called from several threads; the calls are
// serialized on one internal mutex (an OpenCV Net is not re-entrant). For
// parallel detection, create one DbDetector per worker thread.
class DbDetector final : public TextDetector {
 public:
  // Loads the converted detector model.
  //   model_path: usually JoinModelPath(ResolveModelDir(), kPpocrDetModelFile).
  // Errors: NOT_FOUND naming the file when it is missing (with a hint to run
  // scripts/setup.sh); FAILED_PRECONDITION when OpenCV cannot load or run it
  // (not converted, corrupt); INVALID_ARGUMENT for bad options.
  static absl::StatusOr<std::unique_ptr<DbDetector>> Create(const std::string& model_path,
                                                            const DbDetectorOptions& options = {});

  absl::StatusOr<std::vector<TextRegion>> Detect(const cv::Mat& bgr) const override;
  std::string_view name() const override { return "ppocr_v4_db"; }

  // The network input size actually used (after rounding to multiples of 32).
  cv::Size input_size() const { return input_size_; }
  const DbDetectorOptions& options() const { return options_; }

 private:
  DbDetector(cv::dnn::Net net, const DbDetectorOptions& options, cv::Size input_size);

  // Runs the network on a frame already scaled and padded to input_size_;
  // returns the [input_size_] probability map (CV_32FC1).
  absl::StatusOr<cv::Mat> RunNet(const cv::Mat& padded_bgr) const;

  const DbDetectorOptions options_;
  const cv::Size input_size_;
  mutable absl::Mutex mutex_;
  mutable cv::dnn::Net net_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace signmap::ocr
