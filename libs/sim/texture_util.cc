#include "libs/sim/texture_util.h"

#include <vector>

namespace signmap::sim::texture_internal {

cv::Mat ValueNoise(int rows, int cols, double cell_px, bool periodic, Rng* rng) {
  const int gx = std::max(1, static_cast<int>(std::ceil(cols / cell_px))) + (periodic ? 0 : 1);
  const int gy = std::max(1, static_cast<int>(std::ceil(rows / cell_px))) + (periodic ? 0 : 1);
  std::vector<float> lattice(static_cast<size_t>(gx) * gy);
  for (float& v : lattice) v = static_cast<float>(rng->Uniform(-1.0, 1.0));
  cv::Mat out(rows, cols, CV_32F);
  const double sx = periodic ? static_cast<double>(gx) / cols : 1.0 / cell_px;
  const double sy = periodic ? static_cast<double>(gy) / rows : 1.0 / cell_px;
  for (int r = 0; r < rows; ++r) {
    const double fy = r * sy;
    const int y0 = static_cast<int>(fy);
    double ty = fy - y0;
    ty = ty * ty * (3 - 2 * ty);
    const int ya = y0 % gy, yb = periodic ? (y0 + 1) % gy : std::min(y0 + 1, gy - 1);
    float* row = out.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const double fx = c * sx;
      const int x0 = static_cast<int>(fx);
      double tx = fx - x0;
      tx = tx * tx * (3 - 2 * tx);
      const int xa = x0 % gx, xb = periodic ? (x0 + 1) % gx : std::min(x0 + 1, gx - 1);
      const double top = lattice[ya * gx + xa] * (1 - tx) + lattice[ya * gx + xb] * tx;
      const double bot = lattice[yb * gx + xa] * (1 - tx) + lattice[yb * gx + xb] * tx;
      row[c] = static_cast<float>(top * (1 - ty) + bot * ty);
    }
  }
  return out;
}

// Multiplies each pixel of `img` by (1 + modulation).
void Modulate(const cv::Mat& modulation, cv::Mat* img) {
  for (int r = 0; r < img->rows; ++r) {
    const float* m = modulation.ptr<float>(r);
    cv::Vec3b* p = img->ptr<cv::Vec3b>(r);
    for (int c = 0; c < img->cols; ++c) {
      const float g = 1.0f + m[c];
      for (int k = 0; k < 3; ++k) p[c][k] = cv::saturate_cast<uint8_t>(p[c][k] * g);
    }
  }
}

// Adds independent per-pixel grain of amplitude `amp` (relative).
void Grain(double amp, Rng* rng, cv::Mat* img) {
  for (int r = 0; r < img->rows; ++r) {
    cv::Vec3b* p = img->ptr<cv::Vec3b>(r);
    for (int c = 0; c < img->cols; ++c) {
      const float g = 1.0f + static_cast<float>(amp * (rng->Uniform() * 2 - 1));
      for (int k = 0; k < 3; ++k) p[c][k] = cv::saturate_cast<uint8_t>(p[c][k] * g);
    }
  }
}

}  // namespace signmap::sim::texture_internal
