#include "libs/sim/scan_plot.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_format.h"

namespace signmap::sim {
namespace {

// Blue → cyan → green → yellow → red for v in [0, 1] (BGR).
cv::Scalar IntensityColor(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4 * v - 3), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4 * v - 2), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4 * v - 1), 0.0, 1.0);
  return cv::Scalar(255 * b, 255 * g, 255 * r);
}

}  // namespace

cv::Mat PlotScan(const LaserScan& scan, const ScanPlotOptions& options) {
  const int n = std::max(options.size_px, 200);
  cv::Mat img(n, n, CV_8UC3, cv::Scalar(255, 255, 255));
  // Points in base_link.
  std::vector<std::pair<Eigen::Vector2d, float>> points;
  std::vector<Eigen::Vector2d> no_return;
  double max_r = 0;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    if (scan.IsValid(i)) {
      const double r = scan.ranges_m[i];
      points.push_back({options.T_base_laser.Apply(r * dir),
                        i < scan.intensities.size() ? scan.intensities[i] : 0.5f});
      max_r = std::max(max_r, points.back().first.norm());
    } else if (std::isinf(scan.ranges_m[i]) && scan.ranges_m[i] > 0) {
      no_return.push_back(Eigen::Vector2d(options.T_base_laser.x_m, options.T_base_laser.y_m) +
                          Eigen::Vector2d(std::cos(a + options.T_base_laser.yaw_rad),
                                          std::sin(a + options.T_base_laser.yaw_rad)));
    }
  }
  // Fit the view to the 90th percentile of the point distances (a few far
  // points down a corridor would otherwise shrink everything else).
  std::vector<double> dists;
  for (const auto& pt : points) dists.push_back(pt.first.norm());
  double fit = 0;
  if (!dists.empty()) {
    std::nth_element(dists.begin(), dists.begin() + dists.size() * 9 / 10, dists.end());
    fit = dists[dists.size() * 9 / 10];
  }
  const double radius =
      options.view_radius_m > 0 ? options.view_radius_m : std::max(3.0, 1.15 * fit);
  const double s = 0.5 * n / radius;  // px per metre
  const cv::Point2d c(0.5 * n, 0.5 * n);
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(cvRound(c.x - p.y() * s), cvRound(c.y - p.x() * s));
  };

  // Grid (every grid_m, every 5th darker) and axes.
  const double g = options.grid_m > 0 ? options.grid_m : 1.0;
  const int k_max = static_cast<int>(std::ceil(radius / g));
  for (int k = -k_max; k <= k_max; ++k) {
    const cv::Scalar col =
        k == 0 ? cv::Scalar(150, 150, 150)
               : (k % 5 == 0 ? cv::Scalar(200, 200, 200) : cv::Scalar(232, 232, 232));
    line(img, px({k * g, -radius}), px({k * g, radius}), col, 1);
    line(img, px({-radius, k * g}), px({radius, k * g}), col, 1);
  }
  // +inf directions: faint rays to the border.
  for (const Eigen::Vector2d& d : no_return) {
    const Eigen::Vector2d o(options.T_base_laser.x_m, options.T_base_laser.y_m);
    line(img, px(o), px(o + 2.0 * radius * (d - o)), cv::Scalar(225, 215, 245), 1, cv::LINE_AA);
  }
  // Points.
  const int dot = std::max(2, n / 300);
  for (const auto& [p, intensity] : points)
    circle(img, px(p), dot, IntensityColor(intensity), cv::FILLED, cv::LINE_AA);
  // Robot footprint with heading.
  const int rr = std::max(3, cvRound(options.robot_radius_m * s));
  circle(img, px({0, 0}), rr, cv::Scalar(60, 60, 60), 2, cv::LINE_AA);
  arrowedLine(img, px({0, 0}), px({std::max(options.robot_radius_m * 1.8, 8.0 / s), 0}),
              cv::Scalar(0, 0, 200), 2, cv::LINE_AA, 0, 0.3);

  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double fs = n / 1400.0 + 0.2;
  // Scale bar (1 m or the grid step) at the bottom left.
  const int bar = cvRound(g * s);
  const cv::Point b0(20, n - 30), b1(20 + bar, n - 30);
  rectangle(img, cv::Point(10, n - 60), cv::Point(std::max(b1.x + 70, 150), n - 12),
            cv::Scalar(255, 255, 255), cv::FILLED);
  line(img, b0, b1, cv::Scalar(0, 0, 0), 3);
  line(img, b0 + cv::Point(0, -6), b0 + cv::Point(0, 6), cv::Scalar(0, 0, 0), 2);
  line(img, b1 + cv::Point(0, -6), b1 + cv::Point(0, 6), cv::Scalar(0, 0, 0), 2);
  putText(img, absl::StrFormat("%g m", g), b1 + cv::Point(8, 6), font, fs, cv::Scalar(0, 0, 0), 1,
          cv::LINE_AA);
  // Intensity colour bar at the bottom right.
  const int cb_w = n / 4, cb_x = n - cb_w - 20, cb_y = n - 34;
  rectangle(img, cv::Point(cb_x - 130, cb_y - 26), cv::Point(n - 8, n - 6),
            cv::Scalar(255, 255, 255), cv::FILLED);
  for (int i = 0; i < cb_w; ++i)
    line(img, cv::Point(cb_x + i, cb_y), cv::Point(cb_x + i, cb_y + 14),
         IntensityColor(double(i) / (cb_w - 1)), 1);
  const int label_w = cv::getTextSize("intensity", font, fs, 1, nullptr).width;
  putText(img, "intensity", cv::Point(cb_x - label_w - 10, cb_y + 12), font, fs,
          cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  putText(img, "0", cv::Point(cb_x - 4, cb_y - 6), font, fs, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  putText(img, "1", cv::Point(cb_x + cb_w - 6, cb_y - 6), font, fs, cv::Scalar(0, 0, 0), 1,
          cv::LINE_AA);
  // Title and summary.
  int y = 24;
  if (!options.title.empty()) {
    putText(img, options.title, cv::Point(10, y), font, fs * 1.1, cv::Scalar(0, 0, 0), 1,
            cv::LINE_AA);
    y += 22;
  }
  putText(img,
          absl::StrFormat("%d beams, %d valid, %d +inf; view +/-%.1f m; forward = up",
                          static_cast<int>(scan.ranges_m.size()), static_cast<int>(points.size()),
                          static_cast<int>(no_return.size()), radius),
          cv::Point(10, y), font, fs * 0.9, cv::Scalar(70, 70, 70), 1, cv::LINE_AA);
  return img;
}

}  // namespace signmap::sim
