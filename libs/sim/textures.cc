// Procedural textures (textures.h): the random generator, mip pyramids,
// plain surfaces, floors, ceilings and lights. Walls are in wall_texture.cc,
// doors and jambs in door_texture.cc.
#include "libs/sim/textures.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "libs/sim/texture_util.h"

namespace signmap::sim {

using texture_internal::Bgr;
using texture_internal::Grain;
using texture_internal::Modulate;
using texture_internal::ValueNoise;

double Rng::Normal() {
  const double u1 = std::max(Uniform(), 1e-300), u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

MipTexture MipTexture::Build(const cv::Mat& level0, bool wrap) {
  MipTexture tex;
  tex.wrap = wrap;
  cv::Mat level = level0;
  while (true) {
    cv::Mat bgra, padded;
    cv::cvtColor(level, bgra, cv::COLOR_BGR2BGRA);
    cv::copyMakeBorder(bgra, padded, 0, 0, 0, 1, wrap ? cv::BORDER_WRAP : cv::BORDER_REPLICATE);
    tex.levels.push_back(padded);
    if (std::min(level.cols, level.rows) <= 2) break;
    cv::Mat next;
    cv::resize(level, next, cv::Size((level.cols + 1) / 2, (level.rows + 1) / 2), 0, 0,
               cv::INTER_AREA);
    level = next;
  }
  return tex;
}

cv::Mat MakePlainTexture(double width_m, double height_m, double px_per_m, Rgb color,
                         uint64_t seed) {
  const int cols = std::max(2, static_cast<int>(std::lround(width_m * px_per_m)));
  const int rows = std::max(2, static_cast<int>(std::lround(height_m * px_per_m)));
  Rng rng(seed);
  cv::Mat img(rows, cols, CV_8UC3, Bgr(color));
  Grain(0.015, &rng, &img);
  return img;
}

cv::Mat MakeFloorTexture(int size_px, double px_per_m, uint64_t seed) {
  Rng rng(seed);
  static const Rgb kPalette[] = {
      {185, 184, 178}, {192, 180, 160}, {150, 160, 170}, {160, 168, 155}, {170, 150, 130}};
  const Rgb base = kPalette[rng.UniformInt(0, 4)];
  const bool checker = rng.Uniform() < 0.3;
  const int n = std::max(1, static_cast<int>(std::lround(size_px / (0.6 * px_per_m))));
  cv::Mat img(size_px, size_px, CV_8UC3, Bgr(base));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int x0 = i * size_px / n, x1 = (i + 1) * size_px / n;
      const int y0 = j * size_px / n, y1 = (j + 1) * size_px / n;
      double g = 1.0 + rng.Uniform(-0.05, 0.05);
      if (checker && (i + j) % 2 == 1) g *= 0.82;
      img(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(Bgr(base, g));
    }
  }
  // Speckle (terrazzo-like chips), wear, grout.
  for (int k = 0, m = size_px * size_px / 40; k < m; ++k) {
    const int x = rng.UniformInt(0, size_px - 1), y = rng.UniformInt(0, size_px - 1);
    cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
    const double g = rng.Uniform() < 0.5 ? rng.Uniform(0.6, 0.85) : rng.Uniform(1.08, 1.2);
    for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uint8_t>(p[c] * g);
  }
  Modulate(ValueNoise(size_px, size_px, size_px / 8.0, true, &rng) * 0.06, &img);
  Grain(0.02, &rng, &img);
  for (int i = 0; i < n; ++i) {
    const int x = i * size_px / n;
    for (int d : {0, 1}) {
      img.col((x + d) % size_px) *= 0.62;
      img.row((x + d) % size_px) *= 0.62;
    }
  }
  return img;
}

cv::Mat MakeCeilingTexture(int size_px, double px_per_m, uint64_t seed) {
  Rng rng(seed);
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(226, 228, 228));
  Modulate(ValueNoise(size_px, size_px, size_px / 16.0, true, &rng) * 0.03, &img);
  for (int k = 0, m = size_px * size_px / 60; k < m; ++k) {  // acoustic-tile fissures
    const int x = rng.UniformInt(0, size_px - 2), y = rng.UniformInt(0, size_px - 1);
    const double g = rng.Uniform(0.7, 0.9);
    for (int d = 0; d < 2; ++d) {
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x + d);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uint8_t>(p[c] * g);
    }
  }
  const int n = std::max(1, static_cast<int>(std::lround(size_px / (0.6 * px_per_m))));
  const int tile = size_px / n;
  for (int k = 0, m = n * n / 10; k < m; ++k) {  // detectors and vents on some tiles
    const cv::Point c(rng.UniformInt(0, n - 1) * tile + tile / 2,
                      rng.UniformInt(0, n - 1) * tile + tile / 2);
    if (rng.Uniform() < 0.5) {
      cv::circle(img, c, tile / 7, cv::Scalar(245, 245, 245), cv::FILLED, cv::LINE_AA);
      cv::circle(img, c, tile / 7, cv::Scalar(170, 170, 170), 1, cv::LINE_AA);
      cv::circle(img, c + cv::Point(tile / 20, 0), 1, cv::Scalar(40, 40, 200), cv::FILLED);
    } else {
      const cv::Rect v(c.x - tile / 3, c.y - tile / 3, 2 * tile / 3, 2 * tile / 3);
      cv::rectangle(img, v, cv::Scalar(235, 235, 235), cv::FILLED);
      for (int y = v.y + 3; y < v.y + v.height - 2; y += 4) {
        cv::line(img, {v.x + 3, y}, {v.x + v.width - 3, y}, cv::Scalar(120, 120, 120), 1);
      }
      cv::rectangle(img, v, cv::Scalar(160, 160, 160), 1);
    }
  }
  for (int i = 0; i < n; ++i) {  // T-bar grid with a shadow line
    const int x = i * size_px / n;
    for (int d : {0, 1}) {
      img.col((x + d) % size_px).setTo(cv::Scalar(242, 244, 244));
      img.row((x + d) % size_px).setTo(cv::Scalar(242, 244, 244));
    }
    img.col((x + 2) % size_px) *= 0.8;
    img.row((x + 2) % size_px) *= 0.8;
  }
  return img;
}

cv::Mat MakeLightTexture(int width_px, int height_px) {
  cv::Mat img(height_px, width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < height_px; y += 6) img.row(y) = cv::Scalar(238, 240, 240);
  for (int x = 0; x < width_px; x += 6) img.col(x) = cv::Scalar(238, 240, 240);
  const int f = std::max(2, width_px / 16);
  cv::rectangle(img, cv::Rect(0, 0, width_px, height_px), cv::Scalar(150, 150, 150), f);
  return img;
}

}  // namespace signmap::sim
