// A Map from stored data and back (map-service storage, localization-only
// mode): keyframes with pose, keypoints, descriptors and map-point
// associations; map points with position and descriptor. Ids are kept.
// Frames: T_cw maps `map` points into the camera optical frame; p_w in `map`
// [m]; keypoint pixels as extracted (raw) and undistorted (uv).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/vslam/camera.h"
#include "libs/vslam/map.h"

namespace signmap::vslam {

struct StoredKeyFrame {
  int64_t id = -1;
  double stamp_s = 0.0;
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  std::vector<cv::KeyPoint> keypoints;  // raw pixels, octave set
  cv::Mat descriptors;                  // CV_8UC1, keypoints.size() x 32
  std::vector<int64_t> map_points;      // per keypoint, -1 = none
  Pose2D odometry;                      // base_link in odom (optional)
};

struct StoredMapPoint {
  int64_t id = -1;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  // [m, map]
  cv::Mat descriptor;                             // 1 x 32 CV_8UC1
};

struct MapData {
  std::vector<StoredKeyFrame> keyframes;
  std::vector<StoredMapPoint> points;
};

// The stored form of `map`.
MapData ExportMapData(const Map& map);

// Builds a Map: undistorts the keypoints with `camera`, links observations,
// recomputes each point's normal and distance range (its descriptor is kept).
// INVALID_ARGUMENT naming the element ("keyframes[3].descriptors: …",
// "keyframes[3].map_points[17]: unknown point 99", "points[2].p_w: not
// finite") for bad data; ALREADY_EXISTS for duplicated ids.
absl::StatusOr<std::unique_ptr<Map>> BuildMap(const PinholeCamera& camera, const MapData& data);

}  // namespace signmap::vslam
