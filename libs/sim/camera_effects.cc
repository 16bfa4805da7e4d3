// Degradations. Noise uses an inverse-CDF table indexed by 16 random bits so
// one 64-bit draw gives four deviates; noise and vignetting are applied with
// SSE2 (the x86-64 baseline): a 640x480 frame costs ~1 ms.
#include "libs/sim/camera_effects.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "libs/sim/textures.h"

namespace signmap::sim {
namespace {

// Acklam's rational approximation of the standard normal quantile.
double NormalQuantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - 0.02425) return -NormalQuantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

}  // namespace

DegradationParams DegradationFor(Difficulty difficulty) {
  DegradationParams p;
  switch (difficulty) {
    case Difficulty::kClean:
      break;
    case Difficulty::kEasy:
      p.exposure_sigma = 0.04, p.light_falloff = 0.15, p.noise_sigma = 2.0;
      break;
    case Difficulty::kMedium:
      p.exposure_sigma = 0.12, p.light_falloff = 0.4, p.vignette = 0.3;
      p.motion_blur_min_px = 0.0, p.motion_blur_max_px = 5.0;
      p.noise_sigma = 4.0, p.jpeg_quality = 60;
      break;
    case Difficulty::kHard:
      p.exposure_sigma = 0.25, p.light_falloff = 0.6, p.vignette = 0.5;
      p.motion_blur_min_px = 2.0, p.motion_blur_max_px = 9.0;
      p.noise_sigma = 7.0, p.jpeg_quality = 35;
      break;
  }
  return p;
}

FrameEffects DrawFrameEffects(const DegradationParams& params, uint64_t seed,
                              uint64_t frame_index) {
  Rng rng(HashCombine(seed, frame_index));
  FrameEffects e;
  e.exposure = std::clamp(1.0 + params.exposure_sigma * rng.Normal(), 0.4, 1.8);
  e.blur_length_px = rng.Uniform(params.motion_blur_min_px, params.motion_blur_max_px);
  e.blur_angle_rad = rng.Uniform(0.0, M_PI);
  e.noise_seed = rng.Next();
  return e;
}

cv::Mat MakeVignette(cv::Size size, double cx, double cy, double strength) {
  if (strength <= 0) return cv::Mat();
  cv::Mat out(size, CV_16U);
  const double r_max2 =
      std::max({cx * cx + cy * cy, (size.width - cx) * (size.width - cx) + cy * cy,
                cx * cx + (size.height - cy) * (size.height - cy),
                (size.width - cx) * (size.width - cx) + (size.height - cy) * (size.height - cy)});
  for (int v = 0; v < size.height; ++v) {
    uint16_t* row = out.ptr<uint16_t>(v);
    for (int u = 0; u < size.width; ++u) {
      const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r_max2;
      const double fall = 1.0 / ((1.0 + r2) * (1.0 + r2));  // 1 → 1/4 at the corner
      const double g = 1.0 - strength * (1.0 - fall) / 0.75;
      row[u] = static_cast<uint16_t>(std::lround(std::max(0.0, g) * 256.0));
    }
  }
  return out;
}

std::vector<int16_t> MakeNoiseTable(double sigma) {
  if (sigma <= 0) return {};
  std::vector<int16_t> table(65536);
  for (int i = 0; i < 65536; ++i) {
    const double z = NormalQuantile((i + 0.5) / 65536.0) * sigma;
    table[i] = static_cast<int16_t>(std::clamp(std::lround(z), -255L, 255L));
  }
  return table;
}

void ApplyMotionBlur(double length_px, double angle_rad, cv::Mat* bgr) {
  if (!(length_px >= 1.0)) return;
  const int ksize = 2 * static_cast<int>(std::ceil(0.5 * length_px)) + 1;
  cv::Mat kernel(ksize, ksize, CV_32F, cv::Scalar(0));
  const double c = 0.5 * (ksize - 1);
  const int samples = 4 * ksize;
  for (int i = 0; i < samples; ++i) {  // splat points along the line bilinearly
    const double s = length_px * (static_cast<double>(i) / (samples - 1) - 0.5);
    const double x = c + s * std::cos(angle_rad), y = c + s * std::sin(angle_rad);
    const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, ksize - 2);
    const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, ksize - 2);
    const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
    kernel.at<float>(y0, x0) += (1 - ax) * (1 - ay);
    kernel.at<float>(y0, x0 + 1) += ax * (1 - ay);
    kernel.at<float>(y0 + 1, x0) += (1 - ax) * ay;
    kernel.at<float>(y0 + 1, x0 + 1) += ax * ay;
  }
  kernel /= cv::sum(kernel)[0];
  cv::filter2D(*bgr, *bgr, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
}

void ApplyVignetteAndNoise(const cv::Mat& vignette, const std::vector<int16_t>& noise_table,
                           uint64_t seed, cv::Mat* bgr) {
  const bool vig = !vignette.empty(), noise = !noise_table.empty();
  if (!vig && !noise) return;
  const int n = bgr->cols * 3;
  const int n8 = (n + 7) / 8 * 8;
  std::vector<int16_t> add(static_cast<size_t>(n8), 0);
  std::vector<uint16_t> gain(static_cast<size_t>(n8), 256);
  std::vector<uint8_t> tail(8);
  uint64_t state = seed;
  const __m128i zero = _mm_setzero_si128();
  for (int v = 0; v < bgr->rows; ++v) {
    if (noise) {  // four deviates per 64-bit draw
      for (int i = 0; i < n8; i += 4) {
        const uint64_t b = Mix64(state++);
        add[i] = noise_table[b & 0xFFFF];
        add[i + 1] = noise_table[(b >> 16) & 0xFFFF];
        add[i + 2] = noise_table[(b >> 32) & 0xFFFF];
        add[i + 3] = noise_table[b >> 48];
      }
    }
    if (vig) {
      const uint16_t* g = vignette.ptr<uint16_t>(v);
      for (int u = 0; u < bgr->cols; ++u) gain[3 * u] = gain[3 * u + 1] = gain[3 * u + 2] = g[u];
    }
    // SSE2, 8 bytes at a time: (p * gain) >> 8 fits 16 bits, + noise, saturate.
    uint8_t* p = bgr->ptr<uint8_t>(v);
    for (int i = 0; i < n; i += 8) {
      uint8_t* q = p + i;
      const bool partial = i + 8 > n;
      if (partial) {
        std::copy(q, p + n, tail.begin());
        q = tail.data();
      }
      __m128i x = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(q)), zero);
      x = _mm_srli_epi16(
          _mm_mullo_epi16(x, _mm_loadu_si128(reinterpret_cast<const __m128i*>(&gain[i]))), 8);
      x = _mm_add_epi16(x, _mm_loadu_si128(reinterpret_cast<const __m128i*>(&add[i])));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(q), _mm_packus_epi16(x, x));
      if (partial) std::copy(tail.begin(), tail.begin() + (n - i), p + i);
    }
  }
}

absl::Status ApplyJpeg(int quality, cv::Mat* bgr) {
  if (quality <= 0) return absl::OkStatus();
  try {
    std::vector<uint8_t> buf;
    if (!cv::imencode(".jpg", *bgr, buf, {cv::IMWRITE_JPEG_QUALITY, std::clamp(quality, 1, 100)})) {
      return absl::InternalError("JPEG encoding failed");
    }
    cv::Mat decoded = cv::imdecode(buf, cv::IMREAD_COLOR);
    if (decoded.empty() || decoded.size() != bgr->size())
      return absl::InternalError("JPEG decoding failed");
    *bgr = decoded;
  } catch (const cv::Exception& e) {
    return absl::InternalError(e.what());
  }
  return absl::OkStatus();
}

}  // namespace signmap::sim
