// VisualOdometry's bag-of-words side: the keyframe database, relocalization
// when LOST and the start from an existing map (localization-only mode).
// See tracker.h.
#include <algorithm>
#include <limits>
#include <map>

#include "absl/strings/str_cat.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/tracker.h"

namespace signmap::vslam {
namespace {

Eigen::Isometry3d BaseIsometry(const Pose2D& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << p.x_m, p.y_m, 0.0;
  return T;
}

}  // namespace

absl::StatusOr<std::unique_ptr<VisualOdometry>> VisualOdometry::Create(
    const VisualOdometryOptions& options, const Map& map) {
  if (options.vocabulary == nullptr && options.vocabulary_path.empty())
    return absl::InvalidArgumentError(
        "vo: vocabulary or vocabulary_path is needed to start from a map (relocalization)");
  if (map.num_keyframes() == 0) return absl::InvalidArgumentError("vo: map has no keyframes");
  absl::StatusOr<std::unique_ptr<VisualOdometry>> vo = Create(options);
  if (!vo.ok()) return vo.status();
  VisualOdometry& t = **vo;
  t.map_.CopyFrom(map);
  for (auto& [id, kf] : t.map_.mutable_keyframes()) {
    if (kf.bow.empty() || kf.bow_features.empty()) {
      Frame f;
      f.descriptors = kf.descriptors;
      if (absl::Status s = ComputeFrameBow(*t.vocabulary_, t.direct_index_level_, &f); !s.ok())
        return absl::Status(s.code(), absl::StrCat("keyframe ", id, ": ", s.message()));
      kf.bow = std::move(f.bow);
      kf.bow_features = std::move(f.bow_features);
    }
    t.IndexKeyFrame(id);
  }
  t.initialized_ = t.ever_initialized_ = true;
  t.need_relocalization_ = true;
  t.odometry_break_pending_ = true;  // the map's odometry is another session's
  return vo;
}

absl::Status VisualOdometry::InitBow() {
  if (options_.vocabulary != nullptr) {
    vocabulary_ = options_.vocabulary;
  } else if (!options_.vocabulary_path.empty()) {
    absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> v =
        LoadVocabularyFile(options_.vocabulary_path);
    if (!v.ok())
      return absl::Status(v.status().code(),
                          absl::StrCat("vo: vocabulary_path: ", v.status().message()));
    vocabulary_ = *std::move(v);
  }
  if (vocabulary_ == nullptr) {
    if (options_.localization_only)
      return absl::InvalidArgumentError("vo: localization_only needs a vocabulary");
    return absl::OkStatus();
  }
  if (vocabulary_->empty()) return absl::InvalidArgumentError("vo: vocabulary is not loaded");
  absl::StatusOr<std::unique_ptr<bow::KeyframeDatabase>> db =
      bow::KeyframeDatabase::Create(*vocabulary_);
  if (!db.ok()) return db.status();
  keyframe_db_ = *std::move(db);
  direct_index_level_ = DirectIndexLevel(*vocabulary_, options_.bow_direct_index_levels_up);
  return absl::OkStatus();
}

void VisualOdometry::IndexKeyFrame(int64_t keyframe_id) {
  if (keyframe_db_ == nullptr) return;
  KeyFrame* kf = map_.keyframe(keyframe_id);
  if (kf == nullptr || indexed_keyframes_.count(keyframe_id)) return;
  if (kf->bow.empty()) {
    Frame f;
    f.descriptors = kf->descriptors;
    if (!ComputeFrameBow(*vocabulary_, direct_index_level_, &f).ok()) return;
    kf->bow = std::move(f.bow);
    kf->bow_features = std::move(f.bow_features);
  }
  if (kf->bow.empty()) return;  // no features: nothing to find it by
  if (keyframe_db_->Add(static_cast<bow::KeyframeId>(keyframe_id), kf->bow).ok())
    indexed_keyframes_.insert(keyframe_id);
}

void VisualOdometry::SyncKeyframeDatabase() {
  if (keyframe_db_ == nullptr) return;
  for (auto it = indexed_keyframes_.begin(); it != indexed_keyframes_.end();) {
    if (map_.keyframe(*it) == nullptr) {
      (void)keyframe_db_->Erase(static_cast<bow::KeyframeId>(*it));
      it = indexed_keyframes_.erase(it);
    } else {
      ++it;
    }
  }
}

int VisualOdometry::LostFramesBeforeReset() const {
  if (options_.localization_only) return std::numeric_limits<int>::max();
  return keyframe_db_ != nullptr ? options_.relocalization_max_lost_frames
                                 : options_.lost_frames_before_reset;
}

void VisualOdometry::FollowReferenceKeyframe(const Frame& frame) {
  // The keyframe sharing most of the frame's points becomes the reference
  // (localization mode inserts no keyframes to follow).
  std::map<int64_t, int> counts;
  for (int64_t pid : frame.map_points) {
    if (pid < 0) continue;
    const MapPoint* p = map_.point(pid);
    if (p == nullptr) continue;
    for (const auto& obs : p->observations) ++counts[obs.first];
  }
  int best = 0;
  for (const auto& [id, n] : counts) {
    if (n > best) {
      best = n;
      last_keyframe_id_ = reference_keyframe_id_ = id;
    }
  }
}

void VisualOdometry::TryRelocalize(Frame& frame, const Pose2D& odometry, TrackResult* result) {
  result->relocalization_attempted = true;
  const std::string tracking_reason = result->reason;
  result->state = TrackingState::kLost;
  auto fail = [&](const std::string& why) {
    result->reason = why;
    if (!tracking_reason.empty())
      absl::StrAppend(&result->reason, " [tracking: ", tracking_reason, "]");
  };
  if (frame.bow.empty()) {
    if (absl::Status s = ComputeFrameBow(*vocabulary_, direct_index_level_, &frame); !s.ok()) {
      fail(absl::StrCat("relocalization failed: ", s.message()));
      return;
    }
  }
  absl::StatusOr<RelocalizationResult> r =
      Relocalize(camera_, map_, *keyframe_db_, options_.relocalization, &frame);
  if (!r.ok()) {
    fail(absl::StrCat("relocalization failed: ", r.status().message()));
    return;
  }
  if (!r->ok) {
    fail(r->reason);
    return;
  }
  AcceptRelocalization(frame, odometry, *r, result);
}

void VisualOdometry::VerifyByRelocalization(Frame& frame, const Pose2D& odometry,
                                            TrackResult* result) {
  result->relocalization_attempted = true;
  Frame copy = frame;
  if (copy.bow.empty() && !ComputeFrameBow(*vocabulary_, direct_index_level_, &copy).ok()) return;
  absl::StatusOr<RelocalizationResult> r =
      Relocalize(camera_, map_, *keyframe_db_, options_.relocalization, &copy);
  if (!r.ok() || !r->ok || r->inliers <= result->num_tracked) return;
  frame = std::move(copy);
  AcceptRelocalization(frame, odometry, *r, result);
}

void VisualOdometry::AcceptRelocalization(Frame& frame, const Pose2D& odometry,
                                          const RelocalizationResult& r, TrackResult* result) {
  need_relocalization_ = false;
  // The odometry may have jumped (kidnap, another session): the next
  // keyframe gets no odometry edge to the one before it, and the per-frame
  // odometry prior starts from this frame.
  odometry_break_pending_ = true;
  anchor_ = {true, -1, frame.T_cw, odometry};
  result->state = TrackingState::kOk;
  result->reason.clear();
  result->relocalized_keyframe_id = r.keyframe_id;
  result->num_tracked = r.inliers;
  result->T_map_camera = frame.T_map_camera();
  last_keyframe_id_ = reference_keyframe_id_ = r.keyframe_id;
  last_keyframe_index_ = frame.index;
  // The odometry frame moved relative to `map` (kidnap, or a new session):
  // later keyframes' odometry priors are expressed through the new anchor.
  T_map_odom_ = frame.T_map_camera() * (BaseIsometry(odometry) * options_.T_base_camera).inverse();
  if (!options_.localization_only) {
    for (int64_t pid : frame.map_points) {
      if (pid < 0) continue;
      MapPoint* p = map_.point(pid);
      ++p->visible;
      ++p->found;
    }
  }
}

}  // namespace signmap::vslam
