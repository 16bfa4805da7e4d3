// The camera's inner loop: per-pixel ray casting of a Scene into an ideal
// (undistorted) pinhole canvas with a z-buffer, then one shading pass that
// samples the textures bilinearly from a mip level chosen per pixel (per
// plate for plates and signs, from their on-screen size).
//
// The floor and ceiling are infinite planes hit analytically by every ray;
// each quad is tested only over the bounding box of its projection after
// clipping against the near plane, and only when it faces the camera.
// Rays are d = R (x_n, y_n, 1), so the ray parameter of a hit is its optical
// depth z directly.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "libs/sim/camera_scene.h"

namespace signmap::sim {

// An ideal pinhole image: pixel (u, v) looks along ((u - cx)/fx, (v - cy)/fy, 1)
// in the optical frame (pixel centres at integer coordinates, as OpenCV).
struct PinholeCanvas {
  int width = 640, height = 480;
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
};

struct ShadingOptions {
  float exposure = 1.0f;       // global gain applied to every pixel
  float light_falloff = 0.0f;  // 0 = uniform light, 1 = the full light map contrast
  bool want_depth = false;     // fill RasterResult::depth_m
  // Canvas pixels that count towards a text surface's visible pixels (CV_8U,
  // canvas size, nonzero = counted); empty = all.
  cv::Mat count_mask;
};

struct RasterResult {
  cv::Mat bgr;                   // CV_8UC3, canvas size
  cv::Mat depth_m;               // CV_32F optical depth [m], 0 where nothing was hit
  std::vector<int> text_pixels;  // per surface: counted pixels of kPlate / kSign surfaces
};

// Near-plane distance used for clipping and hits [m].
inline constexpr double kNearPlaneM = 0.01;

// Renders `scene` seen from `T_map_camera` (optical frame) into `out`,
// reusing its buffers when they have the right size. Thread-safe for
// distinct `out`.
void RasterizeScene(const Scene& scene, const Eigen::Isometry3d& T_map_camera,
                    const PinholeCanvas& canvas, const ShadingOptions& options, RasterResult* out);

// The surface clipped to the near plane and projected to canvas pixels, as a
// convex polygon (empty when wholly behind the near plane).
std::vector<Eigen::Vector2d> ProjectSurface(const Surface& surface,
                                            const Eigen::Isometry3d& T_camera_map,
                                            const PinholeCanvas& canvas);

// Area of a simple polygon [px^2].
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace signmap::sim
