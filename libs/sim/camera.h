// The simulator's camera: a pinhole camera with plumb_bob distortion mounted
// on the robot, rendering the world's textured walls, floor, ceiling, recessed
// doors, doorplates and signs (text drawn with real fonts through FreeType),
// with selectable image degradations. Also gives the ground truth of what it
// sees: the plates in view with their pixel quadrilaterals, and a depth image.
//
// Frames: the robot's base_link pose in `map` (REP-105); the camera is mounted
// at `mount` on the robot; the camera optical frame is z forward, x right,
// y down (REP-103).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/sim/world.h"

namespace signmap::sim {

// Where the camera sits on the robot and where it looks.
struct CameraMount {
  double x_m = 0.10;       // forward of base_link [m]
  double y_m = 0.0;        // left of base_link [m]
  double height_m = 1.20;  // above the floor [m]
  double pan_rad = 0.0;    // yaw relative to the robot heading, CCW positive
  double tilt_rad = 0.0;   // pitch, positive looks up
};

// Image degradations, from none to hard.
enum class Difficulty { kClean, kEasy, kMedium, kHard };

// Degradations per level (see camera_effects.h for the numbers):
//   kClean   none: uniform lighting, no noise — for geometry tests and demos;
//   kEasy    noise sigma 2, exposure jitter 4 %, mild ceiling-light falloff;
//   kMedium  + motion blur up to 5 px, vignetting, noise sigma 4, JPEG q60;
//   kHard    blur 2-9 px, strong falloff and vignetting, noise 7, JPEG q35.
struct CameraOptions {
  CameraIntrinsics intrinsics;  // 640x480, fx = fy = 525 by default
  Difficulty difficulty = Difficulty::kEasy;
  bool render_depth = false;  // fill RenderedView::depth_m
  uint64_t seed = 1;          // with the frame index, seeds noise and blur
  // Directories searched for TextStyle::font files (<dir>/<font>.ttf|.otf);
  // empty = the system font directories (/usr/share/fonts/truetype/dejavu, ...).
  std::vector<std::string> font_dirs;
  // Texels per metre of the precomputed wall and door textures: 128 gives
  // ~8 mm texels, sharp down to ~0.6 m viewing distance at fx = 525.
  double wall_texture_px_per_m = 128.0;

  // INVALID_ARGUMENT naming the field for an image size outside
  // [1, 8192] px, non-positive or non-finite focal lengths, a non-finite
  // principal point or distortion, or a texture density outside [16, 1024].
  absl::Status Validate() const;
};

// A doorplate or sign the camera sees, with its ground truth.
struct VisibleText {
  enum class Source { kPlate, kSign };
  Source source = Source::kPlate;
  int index = -1;                       // World::doors index (plate) or World::signs index
  std::vector<std::string> lines;       // the true text
  std::vector<cv::Point2f> corners_px;  // top-left, top-right, bottom-right, bottom-left
  double distance_m = 0.0;              // camera centre to the plate centre
  double visible_fraction = 0.0;        // of the plate's area that is unoccluded and in the image
};

struct RenderedView {
  cv::Mat bgr;                     // CV_8UC3, intrinsics.width_px x height_px
  cv::Mat depth_m;                 // CV_32F optical-axis depth [m], 0 = none; empty unless asked
  Eigen::Isometry3d T_map_camera;  // camera optical frame in map
  std::vector<VisibleText> texts;  // plates and signs in view (visible_fraction > 0)
};

// Renders views of one world. Construction precomputes walls, textures and the
// text images of every plate and sign (~250 ms for hotel5's 45 m corridor);
// Render is then const and thread-safe, single-threaded: ~9 ms (kClean) to
// ~13 ms (kHard) per 640x480 frame on one core, ~21 ms with depth and
// distortion (bench/sim_camera_bench.cc).
//
// Rendering: per-pixel ray casting with a z-buffer into an ideal pinhole
// image; with distortion, that image covers the undistorted field of view and
// a precomputed remap produces the distorted frame. Plates and signs are quads
// 2 mm in front of their wall. Ground truth (RenderedView::texts) is computed
// from the same z-buffer: corners are projected with the full plumb_bob model
// (as cv::projectPoints), visible_fraction = plate pixels that won the depth
// test / the plate's projected area. A text with a corner behind the camera is
// not reported.
class CameraRenderer {
 public:
  // INVALID_ARGUMENT for bad options (CameraOptions::Validate) or an invalid
  // world (ValidateWorld); NOT_FOUND when a plate's or sign's font is missing.
  static absl::StatusOr<std::unique_ptr<CameraRenderer>> Create(const World& world,
                                                                const CameraOptions& options);
  virtual ~CameraRenderer() = default;

  // Renders the view of a robot at `T_map_base` with the camera at `mount`.
  // `frame_index` varies the noise between frames deterministically: the
  // same (options.seed, pose, mount, frame_index) gives identical bytes.
  virtual RenderedView Render(const Pose2D& T_map_base, const CameraMount& mount,
                              uint64_t frame_index = 0) const = 0;

  // The camera optical frame in map for a robot pose and mount:
  // T_map_base ∘ Trans(x_m, y_m, height_m) ∘ Rz(pan) ∘ Ry(-tilt) ∘ R_body_optical,
  // where R_body_optical maps optical (z forward, x right, y down) to the
  // camera body (x forward, y left, z up). Positive tilt looks up.
  static Eigen::Isometry3d CameraPose(const Pose2D& T_map_base, const CameraMount& mount);
};

// The pan angle [rad] that turns a camera at `mount` on a robot at `T_map_base`
// toward the centre of the plate of the door nearest the robot (for
// `signmap sim render --face-door`); -1 index when the world has no plates.
struct FacingDoor {
  int door_index = -1;
  double pan_rad = 0.0;
};
FacingDoor PanTowardNearestPlate(const World& world, const Pose2D& T_map_base,
                                 const CameraMount& mount);

}  // namespace signmap::sim
