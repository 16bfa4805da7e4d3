// PatchLrDetector: paper 001's text detector (§IV-B). A logistic-regression
// classifier (patch_lr_model.h) gives every 10x10 window, 3 px apart, a
// probability of text from the 12 features of patch_features.h. The
// probability map is thresholded, positive windows are grouped into
// connected components, components whose box area is below 1/2000 of the
// frame or whose box is taller than wide are rejected, and a tight box is
// put around each remaining one.
//
// The map has one cell per window; cell (c, r) stands for the stride x
// stride pixels at the centre of its window, so boxes hug the text rather
// than the windows' outer edges. An optional horizontal closing of the cell
// map (close_cells) joins the glyphs of a line; 0 is the paper's plain
// connected components.
//
// Cost at 640x480 on one core: ~25 ms (33k windows).
// Thread safety: Detect() is const and keeps no state; share freely.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/patch_lr_model.h"
#include "libs/ocr/text_detector.h"

namespace signmap::ocr {

struct PatchLrDetectorOptions {
  // Probability threshold; a value <= 0 uses the model's own (chosen at
  // training time). Otherwise in (0, 1).
  float threshold = 0.0f;
  // Components whose box area is below this fraction of the frame are
  // rejected (paper 001: 1/2000).
  float min_area_fraction = 1.0f / 2000.0f;  // [0, 1)
  // Reject components whose box is taller than wide (paper 001).
  bool reject_taller_than_wide = true;
  // Closing of the binary cell map with a (2·close_cells + 1) x 1 kernel
  // before the components: bridges the gaps between letters and words
  // (a word space is ~3-5 cells at 30 px glyphs). 0 disables it.
  int close_cells = 2;  // [0, 32]
  // Frames with a side longer than this are rejected (INVALID_ARGUMENT).
  int max_frame_side_px = 4096;  // >= 16

  absl::Status Validate() const;
};

class PatchLrDetector final : public TextDetector {
 public:
  // Errors: INVALID_ARGUMENT for bad options or an invalid model.
  static absl::StatusOr<std::unique_ptr<PatchLrDetector>> Create(
      const PatchLrModel& model, const PatchLrDetectorOptions& options = {});
  // With the weights file at `weights_path`, or the compiled-in shipped
  // weights when it is empty. Errors: as LoadPatchLrModel and Create.
  static absl::StatusOr<std::unique_ptr<PatchLrDetector>> CreateFromFile(
      const std::string& weights_path, const PatchLrDetectorOptions& options = {});

  // TextDetector::Detect. Quads are axis-aligned; score = the mean text
  // probability of the component's windows. Frames need sides of at least
  // 16 px.
  absl::StatusOr<std::vector<TextRegion>> Detect(const cv::Mat& bgr) const override;
  std::string_view name() const override { return "patch_lr"; }

  // The per-window text probability (CV_32FC1, PatchGrid rows x cols) of a
  // frame, for visualisation and the evaluation.
  absl::StatusOr<cv::Mat> ProbabilityMap(const cv::Mat& bgr) const;

  const PatchLrModel& model() const { return model_; }
  const PatchLrDetectorOptions& options() const { return options_; }

 private:
  PatchLrDetector(const PatchLrModel& model, const PatchLrDetectorOptions& options)
      : model_(model), options_(options) {}
  const PatchLrModel model_;
  const PatchLrDetectorOptions options_;
};

}  // namespace signmap::ocr
