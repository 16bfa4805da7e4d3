// One camera image turned into features for tracking: ORB keypoints and
// descriptors (libs/vision), their undistorted positions, a grid over the
// undistorted image for fast radius search, and the per-keypoint map-point
// association filled by tracking. Plain data; not thread-safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/bow/bow_vector.h"
#include "libs/vision/orb_extractor.h"
#include "libs/vslam/camera.h"

namespace signmap::vslam {

// Buckets keypoint indices by undistorted position (cells of cell_px).
class FeatureGrid {
 public:
  FeatureGrid() = default;
  FeatureGrid(const PinholeCamera& camera, const std::vector<Eigen::Vector2d>& uv,
              double cell_px = 16.0);
  // Indices of the keypoints within radius_px of (x, y) [undistorted px]
  // whose octave is in [min_level, max_level] (-1 = no bound).
  std::vector<int> InRadius(const Eigen::Vector2d& xy, double radius_px,
                            const std::vector<cv::KeyPoint>& keypoints,
                            const std::vector<Eigen::Vector2d>& uv, int min_level = -1,
                            int max_level = -1) const;

 private:
  double cell_px_ = 16.0, min_x_ = 0, min_y_ = 0;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> cells_;
};

// Pyramid scale bookkeeping (ORB's 1.2^level).
struct ScalePyramid {
  float scale_factor = 1.2f;
  int num_levels = 8;
  double Scale(int level) const;           // scale_factor^level
  double Sigma2(int level) const;          // Scale(level)^2 [px²], measurement variance
  double InvSigma2(int level) const { return 1.0 / Sigma2(level); }
};

struct Frame {
  int64_t index = -1;    // sequence number given by the caller (tracker)
  double stamp_s = 0.0;  // [s]
  std::vector<cv::KeyPoint> keypoints;  // raw (distorted) level-0 pixels
  std::vector<Eigen::Vector2d> uv;      // undistorted pixels, one per keypoint
  cv::Mat descriptors;                  // CV_8UC1, N x 32
  ScalePyramid pyramid;
  FeatureGrid grid;
  // Per keypoint: the id of the associated map point, -1 = none.
  std::vector<int64_t> map_points;
  // Camera pose: T_cw maps map (world) points into this camera's optical frame.
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  // Bag of words and direct index (see KeyFrame::bow); computed by the
  // tracker only when needed (keyframe insertion, relocalization).
  bow::BowVector bow;
  bow::FeatureVector bow_features;

  size_t size() const { return keypoints.size(); }
  Eigen::Isometry3d T_map_camera() const { return T_cw.inverse(); }
};

// Extracts features of `grey` (CV_8UC1 or CV_8UC3, of the camera's size) and
// fills a Frame. INVALID_ARGUMENT for an empty image, another size or type.
absl::StatusOr<Frame> MakeFrame(int64_t index, double stamp_s, const cv::Mat& image,
                                const vision::OrbExtractor& extractor,
                                const PinholeCamera& camera);

// Hamming distance of two 32-byte ORB descriptors (rows of CV_8UC1 mats).
int DescriptorDistance(const uint8_t* a, const uint8_t* b);
inline int DescriptorDistance(const cv::Mat& a, int row_a, const cv::Mat& b, int row_b) {
  return DescriptorDistance(a.ptr<uint8_t>(row_a), b.ptr<uint8_t>(row_b));
}

}  // namespace signmap::vslam
