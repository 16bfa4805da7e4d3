// SlamSession's camera methods (the laser ones are in slam_session.cc).
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/slam/slam_session.h"

namespace signmap::slam_service {

void SlamSession::UpdateCameraSnapshot() {
  CameraSnapshot& c = camera_snapshot_;
  c.tracked = camera_->tracked_count();
  c.state = camera_->state();
  c.reason = camera_->reason();
  if (camera_->trajectory_size() > 0) {
    c.T_map_camera = camera_->TrajectoryEntry(camera_->trajectory_size() - 1).T_map_camera;
  }
  c.keyframes = static_cast<int64_t>(camera_->num_keyframes());
  c.points = static_cast<int64_t>(camera_->num_points());
  c.stored_keyframes = camera_->stored_keyframe_count();
  c.stored_points = camera_->stored_point_count();
  c.loop_closures = camera_->loop_closure_count();
}

absl::StatusOr<CameraOutcome> SlamSession::AddCameraFrame(int64_t stamp_ns, const cv::Mat& grey) {
  absl::MutexLock cam_lock(&cam_mu_);
  const auto reject = [this](absl::Status s) {
    absl::MutexLock lock(&mu_);
    ++rejected_count_;
    return s;
  };
  if (!camera_) {
    return reject(absl::InvalidArgumentError(
        "camera_frame: the session has no camera (set session.camera in CreateSession)"));
  }
  const CameraIntrinsics& k = camera_->camera().intrinsics;
  if (grey.empty() || grey.type() != CV_8UC1 || grey.cols != k.width_px ||
      grey.rows != k.height_px) {
    return reject(absl::InvalidArgumentError(
        absl::StrCat("camera_frame.image: ", grey.cols, " x ", grey.rows,
                     " px grey expected the session's camera size ", k.width_px, " x ",
                     k.height_px)));
  }
  if (camera_->last_stamp_ns() && stamp_ns <= *camera_->last_stamp_ns()) {
    const int64_t last = *camera_->last_stamp_ns();
    return reject(absl::InvalidArgumentError(absl::StrFormat(
        "camera_frame.stamp: %d.%09d s %s the previous camera frame's %d.%09d s",
        stamp_ns / 1'000'000'000, stamp_ns % 1'000'000'000,
        stamp_ns == last ? "duplicates" : "is before", last / 1'000'000'000,
        last % 1'000'000'000)));
  }
  Pose2D T_odom_base, T_map_odom;
  double stamp_s = 0;
  int64_t t0_ns = 0;
  {
    absl::MutexLock lock(&mu_);
    absl::StatusOr<Pose2D> odom = OdometryAt(stamp_ns, "camera_frame.stamp");
    if (!odom.ok()) {
      ++rejected_count_;
      return odom.status();
    }
    T_odom_base = *odom;
    stamp_s = RelativeS(stamp_ns);
    t0_ns = t0_ns_.value_or(stamp_ns);
    T_map_odom = slam_ ? slam_->T_map_odom() : localizer_->T_map_odom();
  }
  // Visual tracking without the session lock; new keyframe ids come from the
  // counter the laser keyframes use.
  absl::StatusOr<CameraOutcome> out =
      camera_->Track(stamp_ns, stamp_s, t0_ns, grey, T_odom_base, T_map_odom, [this] {
        absl::MutexLock lock(&mu_);
        return next_keyframe_id_++;
      });
  absl::MutexLock lock(&mu_);
  if (!out.ok()) {
    ++rejected_count_;
    return out.status();
  }
  last_camera_stamp_ns_ = stamp_ns;
  ++camera_frame_count_;
  UpdateCameraSnapshot();
  return out;
}

absl::StatusOr<PlaceQueryResult> SlamSession::RecognizePlace(const cv::Mat& grey,
                                                             int max_results,
                                                             double min_score) const {
  absl::MutexLock cam_lock(&cam_mu_);
  if (!camera_) {
    return absl::FailedPreconditionError(
        "name: the session has no camera (set session.camera in CreateSession)");
  }
  return camera_->RecognizePlace(grey, max_results, min_score);
}

std::vector<CameraTrajectoryEntry> SlamSession::CameraTrajectory(int64_t start, int64_t max,
                                                                 bool keyframes_only,
                                                                 int64_t* next) const {
  absl::MutexLock cam_lock(&cam_mu_);
  std::vector<CameraTrajectoryEntry> out;
  *next = -1;
  if (!camera_) return out;
  const std::vector<int64_t>& keys = camera_->keyframe_trajectory_index();
  const int64_t total =
      keyframes_only ? static_cast<int64_t>(keys.size()) : camera_->trajectory_size();
  int64_t i = std::max<int64_t>(start, 0);
  for (; i < total && static_cast<int64_t>(out.size()) < max; ++i) {
    out.push_back(camera_->TrajectoryEntry(keyframes_only ? keys[i] : i));
  }
  *next = i < total ? i : -1;
  return out;
}

VisualMapExport SlamSession::PendingVisualMap() {
  absl::MutexLock cam_lock(&cam_mu_);
  if (!camera_ || config_.mode != SessionMode::kMapping) return {};
  return camera_->Export();
}

vslam::MapData SlamSession::VisualMapSnapshot() const {
  absl::MutexLock cam_lock(&cam_mu_);
  if (!camera_) return {};
  return camera_->MapSnapshot();
}

void SlamSession::MarkVisualStored(const std::vector<int64_t>& keyframe_ids,
                                   const std::vector<int64_t>& point_ids) {
  absl::MutexLock cam_lock(&cam_mu_);
  if (!camera_) return;
  camera_->MarkStored(keyframe_ids, point_ids);
  absl::MutexLock lock(&mu_);
  UpdateCameraSnapshot();
}

}  // namespace signmap::slam_service
