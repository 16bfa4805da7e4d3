#include "libs/vslam/motion_model.h"

#include <algorithm>
#include <cmath>

namespace signmap::vslam {

absl::Status VisualOnlyOptions::Validate() const {
  if (init_min_frames < 1)
    return absl::InvalidArgumentError("vo: visual_only.init_min_frames must be >= 1");
  if (!(init_median_depth > 0) || !std::isfinite(init_median_depth))
    return absl::InvalidArgumentError("vo: visual_only.init_median_depth must be > 0");
  return absl::OkStatus();
}

Eigen::Isometry3d ConstantVelocityModel::Predict() const {
  if (!last_) return Eigen::Isometry3d::Identity();
  if (!velocity_) return *last_;
  return *last_ * *velocity_;
}

void ConstantVelocityModel::Update(const Eigen::Isometry3d& T_map_camera, bool tracked) {
  if (tracked && last_ && last_tracked_) {
    velocity_ = last_->inverse() * T_map_camera;
  } else {
    velocity_.reset();
  }
  last_ = T_map_camera;
  last_tracked_ = tracked;
}

void ConstantVelocityModel::Reset() {
  velocity_.reset();
  last_tracked_ = false;
}

double MedianDepthScale(const std::vector<Eigen::Vector3d>& points_c,
                        const std::vector<bool>& selected, double median_depth) {
  std::vector<double> z;
  for (size_t i = 0; i < points_c.size() && i < selected.size(); ++i)
    if (selected[i]) z.push_back(points_c[i].z());
  if (z.empty()) return 1.0;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double med = z[z.size() / 2];
  return med > 0 ? median_depth / med : 1.0;
}

}  // namespace signmap::vslam
