// Image degradations of the simulated camera, by difficulty: per-frame
// exposure jitter, uneven lighting (ceiling-light falloff, vignetting),
// motion blur along a random direction, Gaussian sensor noise and JPEG
// compression. All randomness is drawn from (seed, frame_index), so a frame
// is reproducible byte for byte.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "absl/status/status.h"
#include "libs/sim/camera.h"

namespace signmap::sim {

struct DegradationParams {
  double exposure_sigma = 0.0;      // relative std of the per-frame exposure gain
  double light_falloff = 0.0;       // contrast of the ceiling-light map, [0, 1]
  double vignette = 0.0;            // relative darkening in the image corners, [0, 1)
  double motion_blur_min_px = 0.0;  // line-kernel length drawn uniformly in [min, max] [px]
  double motion_blur_max_px = 0.0;
  double noise_sigma = 0.0;  // Gaussian noise std [8-bit grey levels]
  int jpeg_quality = 0;      // 1..100; 0 = no compression
};

// The degradations of a difficulty level: kClean none at all; kEasy mild
// noise, exposure and light variation; kMedium adds blur, vignetting and JPEG
// at quality 60; kHard stronger everything and JPEG at quality 35.
DegradationParams DegradationFor(Difficulty difficulty);

// The random draws of one frame.
struct FrameEffects {
  double exposure = 1.0;
  double blur_length_px = 0.0;
  double blur_angle_rad = 0.0;
  uint64_t noise_seed = 0;
};
FrameEffects DrawFrameEffects(const DegradationParams& params, uint64_t seed, uint64_t frame_index);

// Per-pixel vignetting gain in 8.8 fixed point (CV_16U): 1 at the principal
// point falling to 1 - strength at the farthest corner (cos^4-like). Empty
// for strength 0.
cv::Mat MakeVignette(cv::Size size, double cx, double cy, double strength);

// Standard-normal deviates times `sigma`, rounded to whole grey levels,
// indexed by a uniform 16-bit number (inverse CDF table). Empty for sigma 0.
std::vector<int16_t> MakeNoiseTable(double sigma);

// Blurs `bgr` (CV_8UC3) with a normalised line kernel of the given length
// and direction. No-op below one pixel.
void ApplyMotionBlur(double length_px, double angle_rad, cv::Mat* bgr);

// bgr = bgr * vignette + noise, saturated; either may be empty.
void ApplyVignetteAndNoise(const cv::Mat& vignette, const std::vector<int16_t>& noise_table,
                           uint64_t seed, cv::Mat* bgr);

// Round trip through the JPEG codec at `quality`. INTERNAL when the codec
// fails (the image is left unchanged).
absl::Status ApplyJpeg(int quality, cv::Mat* bgr);

}  // namespace signmap::sim
