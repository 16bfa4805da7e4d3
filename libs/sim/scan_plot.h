// A readable picture of one laser scan in the robot frame (for `signmap sim
// render` and debugging): metric grid, robot footprint and heading, the points
// coloured by intensity (blue = 0 … red = 1), the directions of +inf beams as
// faint rays, a scale bar and an intensity colour bar.
//
// Image layout: the robot's +x (forward) points up, +y (left) points left.
// Thread-safe (pure function).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "libs/common/sensor_types.h"

namespace signmap::sim {

struct ScanPlotOptions {
  int size_px = 800;           // square image
  double view_radius_m = 0.0;  // half the shown width; 0 = fit the valid points (≥ 2 m)
  double grid_m = 1.0;         // grid spacing
  double robot_radius_m = 0.20;
  Pose2D T_base_laser;  // sensor mount, to draw points in base_link
  std::string title;    // drawn at the top left when not empty
};

// Returns a CV_8UC3 BGR image of size_px × size_px.
cv::Mat PlotScan(const LaserScan& scan, const ScanPlotOptions& options = {});

}  // namespace signmap::sim
