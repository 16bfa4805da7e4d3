#include "libs/vslam/tum_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/datasets/tum_rgbd.h"
#include "libs/vision/matching_eval.h"

namespace signmap::vslam {
namespace {

double AngleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

// The ground-truth pose nearest in time to `stamp_s` (mocap at 100 Hz: within
// 5 ms; the rotation diagnostics below need no interpolation), or null
// beyond 20 ms.
const datasets::StampedPose3D* NearestTruth(const std::vector<datasets::StampedPose3D>& gt,
                                            double stamp_s) {
  auto it = std::lower_bound(
      gt.begin(), gt.end(), stamp_s,
      [](const datasets::StampedPose3D& p, double t) { return p.stamp_s < t; });
  const datasets::StampedPose3D* best = nullptr;
  if (it != gt.end()) best = &*it;
  if (it != gt.begin() && (!best || stamp_s - (it - 1)->stamp_s < best->stamp_s - stamp_s))
    best = &*(it - 1);
  return best && std::abs(best->stamp_s - stamp_s) <= 0.02 ? best : nullptr;
}

}  // namespace

absl::Status TumEvalOptions::Validate() const {
  if (folder.empty()) return absl::InvalidArgumentError("tum eval: folder is empty");
  if (start_frame < 0) return absl::InvalidArgumentError("tum eval: start_frame must be >= 0");
  if (max_frames < 0) return absl::InvalidArgumentError("tum eval: max_frames must be >= 0");
  return absl::OkStatus();
}

absl::StatusOr<SlamEvalResult> EvaluateOnTum(const TumEvalOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<datasets::TumRgbdSequence> seq = datasets::ReadTumRgbdSequence(options.folder);
  if (!seq.ok()) return seq.status();
  if (seq->groundtruth.empty())
    return absl::FailedPreconditionError(
        absl::StrCat("tum eval: ", options.folder, " has no groundtruth.txt"));
  VisualOdometryOptions vo_options = options.vo;
  vo_options.visual_only.enabled = true;
  if (!options.use_given_intrinsics) vo_options.intrinsics = vision::TumFreiburg1Intrinsics();
  vo_options.T_base_camera = Eigen::Isometry3d::Identity();
  absl::StatusOr<std::unique_ptr<VisualOdometry>> vo = VisualOdometry::Create(vo_options);
  if (!vo.ok()) return vo.status();

  trajectory_eval::Trajectory reference;
  for (const datasets::StampedPose3D& p : seq->groundtruth) {
    reference.stamps_s.push_back(p.stamp_s);
    reference.poses.push_back(p.T_world_sensor());
  }
  SlamEvalResult r;
  bool ever_ok = false;
  // For the loss diagnostics: the last keyframe inserted and the last OK frame.
  int last_kf_frame = -1, last_ok_frame = -1, last_ok_tracked = 0;
  Eigen::Isometry3d T_last_kf = Eigen::Isometry3d::Identity();
  double last_kf_stamp = 0, last_ok_stamp = 0;
  bool previous_ok = false;
  // The first LOST frame of an episode gets where it stands against the
  // keyframe rules: "[after OK frame 340 (120 tracked): 4 frames and 3.2°
  // (estimate; 3.4° true) since keyframe 336, 1.1° true rotation since frame
  // 340]". Paper 002's rule can only have fired if that last OK frame had
  // > μ since its keyframe within 20 frames.
  auto episode_note = [&](int k, double stamp_s) -> std::string {
    if (!previous_ok || last_ok_frame < 0) return "";
    std::string note = absl::StrFormat("after OK frame %d (%d tracked)", last_ok_frame,
                                       last_ok_tracked);
    if (last_kf_frame >= 0) {
      const Eigen::Isometry3d& T_ok = r.estimate.poses.back();
      std::string true_kf = "?";
      const datasets::StampedPose3D* a = NearestTruth(seq->groundtruth, last_kf_stamp);
      const datasets::StampedPose3D* b = NearestTruth(seq->groundtruth, last_ok_stamp);
      if (a && b) {
        true_kf = absl::StrFormat(
            "%.1f°", AngleDeg(a->T_world_sensor().linear().transpose() *
                              b->T_world_sensor().linear()));
      }
      absl::StrAppendFormat(&note, ": %d frames and %.1f° (estimate; %s true) since keyframe "
                            "frame %d", last_ok_frame - last_kf_frame,
                            AngleDeg(T_last_kf.linear().transpose() * T_ok.linear()), true_kf,
                            last_kf_frame);
    }
    const datasets::StampedPose3D* a = NearestTruth(seq->groundtruth, last_ok_stamp);
    const datasets::StampedPose3D* b = NearestTruth(seq->groundtruth, stamp_s);
    if (a && b) {
      absl::StrAppendFormat(&note, ", %.1f° true rotation from it to frame %d",
                            AngleDeg(a->T_world_sensor().linear().transpose() *
                                     b->T_world_sensor().linear()),
                            k);
    }
    return absl::StrCat(" [", note, "]");
  };
  // rgb.txt entries (all 723 frames; depth is not needed for monocular).
  const size_t end = options.max_frames > 0
                         ? std::min(seq->rgb.size(), static_cast<size_t>(options.start_frame +
                                                                         options.max_frames))
                         : seq->rgb.size();
  for (size_t k = options.start_frame; k < end; ++k) {
    datasets::TumRgbdFrame entry;
    entry.rgb_stamp_s = seq->rgb[k].stamp_s;
    entry.rgb_path = seq->rgb[k].path;
    absl::StatusOr<cv::Mat> bgr = datasets::LoadRgb(entry);
    if (!bgr.ok()) return bgr.status();
    cv::Mat grey;
    cv::cvtColor(*bgr, grey, cv::COLOR_BGR2GRAY);
    const auto t0 = std::chrono::steady_clock::now();
    absl::StatusOr<TrackResult> t = (*vo)->Track(entry.rgb_stamp_s, grey, Pose2D{});
    const auto t1 = std::chrono::steady_clock::now();
    if (!t.ok()) return t.status();
    r.track_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    r.keyframe_frame.push_back(t->keyframe_inserted);
    ++r.frames;
    if (t->keyframe_inserted) ++r.keyframes_inserted;
    if (t->keyframe_reason == KeyframeReason::kRotation) ++r.rotation_keyframes;
    switch (t->state) {
      case TrackingState::kOk:
        if (!ever_ok) r.first_ok_frame = static_cast<int>(k);
        ever_ok = true;
        ++r.ok_frames;
        r.estimate.stamps_s.push_back(entry.rgb_stamp_s);
        r.estimate.poses.push_back(t->T_map_camera);
        r.estimate_map.push_back((*vo)->num_resets());
        break;
      case TrackingState::kLost:
        ++r.lost_frames;
        r.lost_reasons.push_back(absl::StrFormat("frame %d: %s%s", k, t->reason,
                                                 episode_note(static_cast<int>(k),
                                                              entry.rgb_stamp_s)));
        break;
      case TrackingState::kNotInitialized:
        if (ever_ok) {
          ++r.lost_frames;  // re-initializing after a reset counts as lost
          r.lost_reasons.push_back(absl::StrFormat("frame %d: %s", k, t->reason));
        } else {
          ++r.not_initialized_frames;
        }
        break;
    }
    previous_ok = t->state == TrackingState::kOk;
    if (previous_ok) {
      last_ok_frame = static_cast<int>(k);
      last_ok_tracked = t->num_tracked;
      last_ok_stamp = entry.rgb_stamp_s;
      if (t->keyframe_inserted) {
        last_kf_frame = static_cast<int>(k);
        last_kf_stamp = entry.rgb_stamp_s;
        T_last_kf = t->T_map_camera;
      }
    }
  }
  r.resets = (*vo)->num_resets();
  r.keyframes = static_cast<int>((*vo)->map().num_keyframes());
  r.map_points = static_cast<int>((*vo)->map().num_points());
  r.ate_alignment = "Sim(3)";
  if (absl::Status s = ComputeSim3Ate(reference, /*single_map=*/true, &r); !s.ok()) return s;
  r.ate_rmse_m = r.sim3_ate_rmse_m;
  return r;
}

}  // namespace signmap::vslam
