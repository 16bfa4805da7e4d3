// The visual front end on a TUM RGB-D sequence (monocular: the RGB images
// only, turned to grey; no odometry, so VisualOdometryOptions::visual_only is
// forced on — motion_model.h). Used by `signmap eval slam` (part vo) for
// tum_fr1_rpy, paper 002's tracking-loss case (nearly pure rotation).
//
// Figures (SlamEvalResult, evaluation.h): frames OK / LOST / not yet
// initialized, resets, keyframes inserted (and by paper 002's rotation rule),
// map points, and the Sim(3)-aligned ATE RMSE [m] of the camera positions
// against groundtruth.txt (T_mocap_camera, optical centre) over the OK frames
// of the map with most OK frames (a reset starts a map with a new scale).
// SE(3) ATE is not given: the monocular scale is arbitrary.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "libs/vslam/evaluation.h"
#include "libs/vslam/tracker.h"

namespace signmap::vslam {

struct TumEvalOptions {
  std::string folder;  // the sequence (rgb.txt, groundtruth.txt)
  // intrinsics: the TUM freiburg1 calibration with its distortion
  // (vision::TumFreiburg1Intrinsics) unless use_given_intrinsics.
  VisualOdometryOptions vo;
  bool use_given_intrinsics = false;
  int start_frame = 0;  // first rgb entry used (initialization may fail on pure rotation)
  int max_frames = 0;   // 0 = to the end

  absl::Status Validate() const;  // INVALID_ARGUMENT naming the field
};

// NOT_FOUND / INVALID_ARGUMENT from the reader (datasets/tum_rgbd.h) or the
// options; FAILED_PRECONDITION when the sequence has no groundtruth.txt.
absl::StatusOr<SlamEvalResult> EvaluateOnTum(const TumEvalOptions& options);

}  // namespace signmap::vslam
