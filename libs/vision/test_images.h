// Synthetic images for the vision tests (header-only; tests only).
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace signmap::vision::testing {

// A 640x480 grey random texture: blurred uniform noise plus 300 random filled
// rectangles (many corners). The same `seed` gives the same image.
inline cv::Mat RandomTexture(uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat img(480, 640, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3.0);
  for (int i = 0; i < 300; ++i) {
    const cv::Point p(rng.uniform(0, 640), rng.uniform(0, 480));
    cv::rectangle(img, cv::Rect(p, cv::Size(rng.uniform(6, 40), rng.uniform(6, 40))),
                  cv::Scalar(rng.uniform(0, 255)), cv::FILLED);
  }
  return img;
}

}  // namespace signmap::vision::testing
