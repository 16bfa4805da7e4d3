// Internal helpers of the procedural textures (textures.h): paint noise,
// grain and the wall coordinate mapping shared by the wall, door and jamb
// generators. Not a public API: include only from libs/sim's *_texture.cc
// and textures.cc.
//
// Images are CV_8UC3 BGR as in textures.h. Thread safety: pure functions;
// each call draws from the caller's Rng.
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "libs/sim/textures.h"

namespace signmap::sim::texture_internal {

// `c` as an OpenCV BGR scalar, each channel scaled by `gain` (capped at 255).
inline cv::Scalar Bgr(Rgb c, double gain = 1.0) {
  return cv::Scalar(std::min(255.0, c.b * gain), std::min(255.0, c.g * gain),
                    std::min(255.0, c.r * gain));
}

// Smooth value noise in [-1, 1] with lattice cells of `cell_px` pixels;
// periodic with the image size when `periodic` (sizes divisible by the cell).
// CV_32F, rows x cols.
cv::Mat ValueNoise(int rows, int cols, double cell_px, bool periodic, Rng* rng);

// Multiplies each pixel of `img` by (1 + modulation) (CV_32F, img's size).
void Modulate(const cv::Mat& modulation, cv::Mat* img);

// Adds independent per-pixel grain of amplitude `amp` (relative).
void Grain(double amp, Rng* rng, cv::Mat* img);

// Maps wall coordinates (x along, z height, metres) to pixels of a wall
// texture `height_m` tall at `ppm` pixels per metre (row 0 at the top).
struct WallPx {
  double ppm, height_m;
  int X(double x_m) const { return static_cast<int>(std::lround(x_m * ppm)); }
  int Y(double z_m) const { return static_cast<int>(std::lround((height_m - z_m) * ppm)); }
  cv::Rect Box(double x0, double z_bottom, double w, double h) const {
    return cv::Rect(cv::Point(X(x0), Y(z_bottom + h)), cv::Point(X(x0 + w), Y(z_bottom)));
  }
};

}  // namespace signmap::sim::texture_internal
