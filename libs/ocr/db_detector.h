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

#include <array>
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
#include "libs/ocr/doorplate_detector.h"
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

// A second, closer look at text the first pass may have missed (issue 3).
// At a small network input (480x352 for a 640x480 frame) DB does not find a
// doorplate 1.3-1.6 m away (text ~14 px high in the map): its probability
// map shows at most a weak blob there. The second look takes the places
// where a plate may be — paper 003's doorplate candidates (DoorplateDetector,
// ~2 ms) and weak first-pass evidence (regions of the map above
// weak_binary_threshold with a mean of at least weak_min_score that gave no
// box) — drops those that already hold a first-pass box, and runs the same
// network on an upscaled window around each remaining one. Frames whose
// plates were found in the first pass pay only the cue search.
struct DbSecondLookOptions {
  bool enabled = true;
  // Cue sources.
  bool plate_cues = true;  // doorplate candidates (colour range: `doorplate`)
  // Looser than DoorplateDetector's defaults (a false cue costs one small
  // inference at most): lighter borders (Y up to 160) find plates on dim,
  // noisy frames too. Its adaptive_c is replaced by each plate_adaptive_c.
  DoorplateDetectorOptions doorplate = [] {
    DoorplateDetectorOptions o;
    o.y_max = 160;
    o.adaptive_c = 2.0;
    return o;
  }();
  // The doorplate filter runs once per adaptive constant here (each ~2 ms
  // at 640x480), replacing doorplate.adaptive_c, and the candidates of all
  // runs are cues: a weak constant (2) keeps thin, low-contrast borders of
  // dim frames, a stronger one (5) keeps the border of a blurred plate from
  // merging with its text and the wall noise (then the contour is no
  // quadrilateral). Empty = doorplate.adaptive_c alone.
  std::vector<double> plate_adaptive_c = {2.0, 5.0};
  // A plate cue that holds first-pass text is still looked at when that
  // text spans less than this fraction of the plate's width (DB cuts a
  // blurred number short: "51" of "515"); the second-look boxes then
  // replace the first-pass boxes inside the plate. 0 disables.
  float plate_min_text_width_fraction = 0.65f;  // [0, 1]
  // The ink fallback, a last resort for a plate left without a box after the
  // second look (DB sees no text on a far, blurred plate even upscaled):
  // the ink lines (PlateInkLines) of one plate become its boxes, from the
  // image alone (score = their ink fraction). Candidate plates, in order: the
  // doorplate cues the second look had a window on and no box overlaps,
  // then — on a frame without boxes, when light_plate_cues — light
  // rectangles holding an ink line (FindLightPlates), which survive the
  // horizontal motion blur that erases a far plate's side borders. Only
  // plates at most
  // ink_fallback_max_plate_height_px high in the frame (near plates are DB's
  // own work); 0 disables the fallback.
  float ink_fallback_max_plate_height_px = 80.0f;  // >= 0
  // The fallback also runs on a frame that HAS boxes (elsewhere: a notice
  // board, a door window), but there only on doorplate cues the second look
  // had a window on, found no text in, and that no box overlaps (by more
  // than 0.2 of the smaller box): a far plate DB sees no text on is no less
  // missed when the frame holds other text. Light plates (a weaker cue) are
  // used on frames without boxes only.
  bool ink_fallback_beside_boxes = true;
  // Doorplate cues read by the fallback must fill at least this fraction of
  // their minimum-area rectangle (DoorplateDetector's score; simulator
  // plates 0.84-0.98 even 35 degrees off-axis, a ragged real-photo
  // contour 0.57). 0 disables.
  float ink_fallback_min_rectangularity = 0.75f;  // [0, 1]
  // ... and be white or grey: mean chroma inside the quad (QuadChroma) at
  // most this (simulator plates 0.8-3.7; coloured quads on ICDAR 2015
  // photos, 15-24, gave false lines). 255 disables.
  double ink_fallback_max_chroma = 10.0;  // [0, 255]
  bool light_plate_cues = true;
  LightPlateOptions light_plate;
  PlateInkOptions plate_ink;
  bool weak_cues = true;  // weak first-pass evidence
  float weak_binary_threshold = 0.1f;  // (0, 1), below the first pass's
  float weak_min_score = 0.3f;         // [0, 1]
  // Window around a cue [frame px]: the cue box scaled by window_scale about
  // its centre, at least min_window_width_px x min_window_height_px, clipped
  // to the frame.
  float window_scale = 2.0f;  // >= 1
  int min_window_width_px = 96;   // > 0
  int min_window_height_px = 64;  // > 0
  // Network input of the second look [px] (rounded to multiples of 32); the
  // window is scaled to fit it, by at most max_upscale.
  int input_width_px = 224;
  int input_height_px = 160;
  float max_upscale = 3.0f;  // >= 1
  // A first-pass box whose shorter side is below this many first-pass map
  // pixels is small text that DB may have cut short ("28" of "528"): it is a
  // cue too, and second-look boxes on it replace it. 0 disables.
  float small_text_map_px = 10.0f;  // >= 0
  // At most this many windows per frame (plate cues first, then small
  // boxes, then weak cues by score).
  int max_windows = 2;  // >= 0

  absl::Status Validate() const;
};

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
  DbSecondLookOptions second_look;
  // Run one inference on a blank frame in Create(), so that the first
  // request does not pay OpenCV's lazy layer initialisation (~1 s).
  bool warm_up = true;

  absl::Status Validate() const;
};

// What one Detect() call did and what it cost (profiling; DetectWithStats).
// Times are CPU time of the calling thread [ms] (CLOCK_THREAD_CPUTIME_ID).
struct DbDetectStats {
  int first_pass_inferences = 0;   // 0 or 1
  cv::Size first_pass_input_px;    // network input of the first pass
  int second_look_inferences = 0;  // one per second-look window
  std::vector<cv::Size> window_sizes_px;  // each window in frame px
  int plate_cues = 0;              // doorplate-filter candidates (all runs, deduplicated)
  int weak_cues = 0;               // weak first-pass blobs
  int small_box_cues = 0;          // small first-pass boxes
  bool ink_fallback_ran = false;   // PlateInkFallback was called
  int ink_fallback_lines = 0;      // boxes it added
  double first_pass_net_ms = 0.0;  // blob + forward of the first pass
  double first_pass_post_ms = 0.0; // resize + DB post-processing of the first pass
  double cues_ms = 0.0;            // doorplate filter runs + weak cues + windows
  double second_look_ms = 0.0;     // all second-look windows (net + post-processing)
  double ink_fallback_ms = 0.0;
  double total_ms = 0.0;
};

// Thread safety: Detect() may be called from several threads; the calls are
// serialized on one internal mutex (an OpenCV Net is not re-entrant). For
// parallel detection, create one DbDetector per worker thread.
// Where the second look may look (frame px).
struct SecondLookCue {
  cv::Rect2f box_px;
  // The cue is a small first-pass box itself: it is not "covered" by it.
  bool refines_found = false;
  // The cue is a plate: it is covered only when the found text inside it
  // spans at least min_text_width_fraction of its width (0: any text).
  float min_text_width_fraction = 0.0f;
  // The cue is a doorplate-filter plate with these corners (TL, TR, BR, BL
  // frame px): the ink fallback may read it.
  bool is_plate = false;
  std::array<cv::Point2f, 4> plate_quad{};
  float plate_rectangularity = 0.0f;  // DoorplateDetector's score, [0, 1]
};

// The second-look windows of a frame (see DbSecondLookOptions), in frame
// pixels: a cue that contains the centre of a `found` region is skipped
// (unless it refines_found, or the found regions whose centres it contains
// span less than its min_text_width_fraction of its width: horizontal
// extent of their union over the cue's width); overlapping windows are
// merged; at most options.max_windows, in cue order.
//   cues: most important first.
std::vector<cv::Rect> SecondLookWindows(const std::vector<SecondLookCue>& cues,
                                        const std::vector<TextRegion>& found,
                                        cv::Size frame_size, const DbSecondLookOptions& options);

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
  // Detect() that also fills `stats` (when not null) with what it did.
  absl::StatusOr<std::vector<TextRegion>> DetectWithStats(const cv::Mat& bgr,
                                                          DbDetectStats* stats) const;
  std::string_view name() const override { return "ppocr_v4_db"; }

  // The network input size actually used (after rounding to multiples of 32).
  cv::Size input_size() const { return input_size_; }
  // That of the second look (empty when it is disabled).
  cv::Size second_look_input_size() const { return second_size_; }
  const DbDetectorOptions& options() const { return options_; }

 private:
  DbDetector(cv::dnn::Net net, cv::dnn::Net second_net,
             std::vector<std::unique_ptr<DoorplateDetector>> doorplates,
             const DbDetectorOptions& options,
             cv::Size input_size, cv::Size second_size);

  // Runs the first-pass net (or the second look's) on an image already
  // scaled and padded to its input size; returns the probability map
  // (CV_32FC1, the input size).
  absl::StatusOr<cv::Mat> RunNet(bool second_look, const cv::Mat& padded_bgr) const
      ABSL_LOCKS_EXCLUDED(mutex_);
  // Scales `image` to fit that net's input (by at most max_scale), pads it,
  // runs the net and post-processes; returns the regions in `image` pixels
  // and, when prob_out is set, the probability map of the scaled image and
  // the scale (map px per image px).
  absl::StatusOr<std::vector<TextRegion>> DetectScaled(bool second_look, const cv::Mat& image,
                                                       double max_scale, cv::Mat* prob_out,
                                                       cv::Point2f* scale_out,
                                                       DbDetectStats* stats) const;
  // The second look on a frame whose first pass gave `found` (frame px)
  // from the probability map `prob` (first-pass map px = frame px * scale).
  // Appends its regions to `found`.
  absl::Status SecondLook(const cv::Mat& frame, const cv::Mat& prob, cv::Point2f scale,
                          std::vector<TextRegion>* found, DbDetectStats* stats) const;

  // The ink fallback (DbSecondLookOptions::ink_fallback_max_plate_height_px):
  // appends to `found` the ink lines of the first candidate plate that holds
  // any — doorplate cues that got one of `windows` and that no region of
  // `found` overlaps, then (only when `found` is empty) light plates.
  absl::Status PlateInkFallback(const cv::Mat& frame, const std::vector<SecondLookCue>& cues,
                                const std::vector<cv::Rect>& windows,
                                std::vector<TextRegion>* found, DbDetectStats* stats) const;

  const DbDetectorOptions options_;
  const cv::Size input_size_;
  const cv::Size second_size_;
  // One per DbSecondLookOptions::plate_adaptive_c (empty without plate cues).
  const std::vector<std::unique_ptr<DoorplateDetector>> doorplates_;
  mutable absl::Mutex mutex_;
  mutable cv::dnn::Net net_ ABSL_GUARDED_BY(mutex_);
  mutable cv::dnn::Net second_net_ ABSL_GUARDED_BY(mutex_);  // a net per input size
};

}  // namespace signmap::ocr
