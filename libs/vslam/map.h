// The visual map: keyframes, map points and their observations, with the
// covisibility relation (two keyframes are covisible when they observe common
// map points; the weight is the number of shared points). Plain data owned by
// one Map object; ids are assigned by the Map (no static counters). Not
// thread-safe: the tracker owns its Map.
//
// Frames: map points p_w in `map` [m]; keyframe poses as T_cw (map → camera
// optical frame).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "libs/bow/bow_vector.h"
#include "libs/common/sensor_types.h"
#include "libs/vslam/frame.h"

namespace signmap::vslam {

struct MapPoint {
  int64_t id = -1;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  // position in map [m]
  cv::Mat descriptor;                             // 1 x 32 CV_8UC1, the most representative
  std::map<int64_t, int> observations;            // keyframe id → keypoint index
  int64_t first_keyframe = -1;                    // keyframe that created it
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // mean viewing direction (unit)
  double min_distance_m = 0.0, max_distance_m = 1e9;  // scale-invariance range [m]
  int visible = 1;  // frames in whose view it projected
  int found = 1;    // frames that matched it
  double FoundRatio() const { return static_cast<double>(found) / std::max(1, visible); }
};

struct KeyFrame {
  int64_t id = -1;
  int64_t frame_index = -1;
  double stamp_s = 0.0;
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  std::vector<cv::KeyPoint> keypoints;
  std::vector<Eigen::Vector2d> uv;  // undistorted px
  cv::Mat descriptors;
  ScalePyramid pyramid;
  std::vector<int64_t> map_points;  // per keypoint, -1 = none
  Pose2D odometry;                  // base_link in odom at this keyframe
  // The pose wheel odometry gives this keyframe, expressed in `map`
  // (T_map_odom · T_odom_base · T_base_camera, inverted); used as a weak
  // prior in local BA against monocular scale drift.
  bool has_odometry_prior = false;
  Eigen::Isometry3d T_cw_odometry = Eigen::Isometry3d::Identity();
  // Bag of words of `descriptors` (libs/bow, the tracker's vocabulary),
  // L1-normalised TF-IDF; `bow_features` is the direct index (node at the
  // tracker's direct-index level → keypoint indices) for guided matching.
  // Both empty when the tracker runs without a vocabulary. Filled when the
  // keyframe is made (Frame::bow is copied by AddKeyFrame).
  bow::BowVector bow;
  bow::FeatureVector bow_features;

  Eigen::Vector3d CameraCentre() const { return T_cw.inverse().translation(); }
  int NumTrackedPoints(int min_observations = 1) const;  // filled by Map
  const class Map* map = nullptr;
};

class Map {
 public:
  Map() = default;
  Map(const Map&) = delete;
  Map& operator=(const Map&) = delete;

  // Replaces this map by a deep copy of `other` (ids, poses, points,
  // descriptors, BoW vectors; the keyframes' back-pointers point here).
  void CopyFrom(const Map& other);

  // Stored data (map_io.h): a keyframe / point with its id kept. The
  // keyframe's map_points must be -1 (links are made by AddObservation);
  // ALREADY_EXISTS for a used id, INVALID_ARGUMENT for a negative id or
  // inconsistent sizes (keypoints, uv, descriptors rows, map_points).
  absl::Status InsertKeyFrame(KeyFrame keyframe);
  absl::Status InsertMapPoint(MapPoint point);

  // A keyframe copied from `frame` (its map-point associations are NOT
  // registered as observations: call AddObservation for each).
  KeyFrame& AddKeyFrame(const Frame& frame, const Pose2D& odometry);
  // A new point at p_w [m] with `descriptor` (copied), created by `keyframe`.
  MapPoint& AddMapPoint(const Eigen::Vector3d& p_w, const cv::Mat& descriptor,
                        int64_t first_keyframe);
  // Links point ↔ keyframe keypoint (both directions).
  void AddObservation(int64_t point_id, int64_t keyframe_id, int keypoint_index);
  // Unlinks, and erases the point when fewer than 1 observation remains.
  void EraseObservation(int64_t point_id, int64_t keyframe_id);
  // Removes a point and all its links.
  void ErasePoint(int64_t point_id);
  // Recomputes normal, distance range and the representative descriptor
  // (the observation descriptor with the least median distance to the others).
  void UpdatePoint(int64_t point_id);

  MapPoint* point(int64_t id);
  const MapPoint* point(int64_t id) const;
  KeyFrame* keyframe(int64_t id);
  const KeyFrame* keyframe(int64_t id) const;
  const std::map<int64_t, MapPoint>& points() const { return points_; }
  const std::map<int64_t, KeyFrame>& keyframes() const { return keyframes_; }
  std::map<int64_t, MapPoint>& mutable_points() { return points_; }
  std::map<int64_t, KeyFrame>& mutable_keyframes() { return keyframes_; }
  size_t num_points() const { return points_.size(); }
  size_t num_keyframes() const { return keyframes_.size(); }

  // Covisible keyframes of `keyframe_id` with weights (shared points),
  // sorted by weight descending; at most `max_count` (0 = all), only those
  // with weight >= min_weight.
  std::vector<std::pair<int64_t, int>> Covisible(int64_t keyframe_id, size_t max_count = 0,
                                                 int min_weight = 1) const;

  void Clear();

 private:
  std::map<int64_t, KeyFrame> keyframes_;
  std::map<int64_t, MapPoint> points_;
  int64_t next_keyframe_id_ = 0;
  int64_t next_point_id_ = 0;
};

}  // namespace signmap::vslam
