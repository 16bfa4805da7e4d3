// Placing an OCR line on the map the way a robot does (paper 001 §IV-C "place
// these text strings accurately on the map"): the camera ray through the
// centre of the line's quad is intersected with the 2D laser scan taken at the
// same moment, the height comes from the ray's elevation, and the wall normal
// from a line fitted to the scan points around the hit. Paper 001 used a
// stereo depth image; a 2D laser plus vertical walls gives the same point.
//
// Frames: map (REP-103); camera optical frame (z forward, x right, y down);
// scans in the laser frame with REP-117 ranges. Metres, radians.
// Used by the semantic-map evaluation (libs/eval map_eval_run.cc) and the
// demo robot client (clients/demo_robot) alike, so that both place text the
// same way. Thread safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <opencv2/core/types.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"

namespace signmap::placement {

struct WallPlacementOptions {
  // Consecutive scan points farther apart than this are not joined (a gap or
  // a depth jump, e.g. a door jamb seen edge-on): the ray must cross the
  // scan polyline between two adjacent valid beams [m].
  double max_point_gap_m = 0.35;
  // Scan points within this distance of the hit take part in the local line
  // fit that gives the normal [m].
  double normal_fit_radius_m = 0.3;
  // Hits farther than this (horizontal, camera to wall) are dropped: text is
  // unreadable there and the bearing error grows with range [m].
  double max_range_m = 8.0;
  // Hits closer than this are dropped (the robot's own body) [m].
  double min_range_m = 0.2;
};

// Where a line was placed.
struct WallPlacement {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // on the wall, map [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      // unit, horizontal, toward the camera
  double range_m = 0.0;                                  // horizontal camera → wall distance [m]
  double fit_rms_m = 0.0;  // RMS distance of the fitted scan points to the line [m]
  int fit_points = 0;      // scan points in the fit
};

// Why a line could not be placed (NOT_FOUND messages start with these).
inline constexpr char kNoWallHit[] = "no wall hit";  // the ray crosses no joined scan segment
                                                     // (e.g. REP-117 +inf beams there)
inline constexpr char kOutOfRange[] = "out of range";

// Places the text whose quad centre is `center_px` (image pixels of a frame
// with `intrinsics`, distortion undone when present) seen by a camera at
// `T_map_camera`, using `scan` taken by a laser at `T_map_laser` (2D, map).
// Errors: NOT_FOUND "no wall hit…" / "out of range…" when the ray meets no
// usable wall (the caller skips the read); INVALID_ARGUMENT for an
// uncalibrated camera or an empty scan.
absl::StatusOr<WallPlacement> PlaceOnWall(const cv::Point2f& center_px,
                                          const CameraIntrinsics& intrinsics,
                                          const Eigen::Isometry3d& T_map_camera,
                                          const LaserScan& scan, const Pose2D& T_map_laser,
                                          const WallPlacementOptions& options = {});

// The centre of a quad (mean of its corners) [px].
cv::Point2f QuadCenter(const std::array<cv::Point2f, 4>& quad_px);

}  // namespace signmap::placement
