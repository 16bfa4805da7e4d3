// Door recesses: the door leaf (MakeDoorTexture) and the jambs
// (MakeJambTexture).
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "libs/sim/texture_util.h"
#include "libs/sim/textures.h"

namespace signmap::sim {

using texture_internal::Bgr;
using texture_internal::Grain;
using texture_internal::Modulate;
using texture_internal::ValueNoise;
using texture_internal::WallPx;

cv::Mat MakeDoorTexture(const DoorTextureSpec& spec) {
  const double ppm = spec.px_per_m;
  const int cols = std::max(4, static_cast<int>(std::lround(spec.width_m * ppm)));
  const int rows = std::max(4, static_cast<int>(std::lround(spec.wall_height_m * ppm)));
  Rng rng(spec.seed);
  WallTextureSpec above;
  above.length_m = spec.width_m;
  above.height_m = spec.wall_height_m;
  above.px_per_m = ppm;
  above.paint = spec.paint;
  above.furnished = false;
  above.seed = rng.Next();
  cv::Mat img = MakeWallTexture(above);
  const WallPx w{ppm, spec.wall_height_m};
  const double hd = std::min(spec.door_height_m, spec.wall_height_m);
  const int top = std::clamp(w.Y(hd), 0, rows - 1);
  cv::Mat door = img.rowRange(top, rows);
  door.setTo(Bgr(spec.frame));
  Grain(0.01, &rng, &door);

  // The leaf inside a 4.5 cm frame: wood grain runs vertically.
  const int f = std::max(2, static_cast<int>(0.045 * ppm));
  const cv::Rect leaf(f, top + f, cols - 2 * f, rows - top - f);
  if (leaf.width < 4 || leaf.height < 4) return img;
  cv::Mat l = img(leaf);
  l.setTo(Bgr(spec.door));
  cv::Mat grain = ValueNoise(leaf.height, leaf.width, 0.02 * ppm, false, &rng);
  cv::Mat streaks;
  cv::resize(ValueNoise(8, leaf.width, 1.5, false, &rng), streaks, leaf.size(), 0, 0,
             cv::INTER_LINEAR);
  Modulate(grain * 0.02 + streaks * 0.06, &l);
  Grain(0.015, &rng, &l);
  cv::rectangle(img, leaf, Bgr(spec.door, 0.55), 1);
  cv::line(img, {leaf.x, leaf.y}, {leaf.x + leaf.width, leaf.y}, cv::Scalar(40, 40, 40), 2);

  auto leaf_box = [&](double x0, double z0, double wd, double ht) {
    return cv::Rect(cv::Point(leaf.x + static_cast<int>(x0 * ppm), w.Y(z0 + ht)),
                    cv::Point(leaf.x + static_cast<int>((x0 + wd) * ppm), w.Y(z0)));
  };
  const double leaf_w = leaf.width / ppm;
  const double style = rng.Uniform();
  if (style < 0.5) {  // two raised panels with bevels
    const double m = 0.12;
    for (const auto& [z0, ht] : {std::pair{0.25, 0.75}, std::pair{1.15, hd - 1.15 - m}}) {
      if (ht <= 0.1) continue;
      const cv::Rect p = leaf_box(m, z0, leaf_w - 2 * m, ht);
      cv::rectangle(img, p, Bgr(spec.door, 0.6), 2);
      cv::line(img, {p.x + 2, p.y + p.height}, {p.x + p.width, p.y + p.height}, Bgr(spec.door, 1.3),
               2);
      cv::line(img, {p.x + p.width, p.y + 2}, {p.x + p.width, p.y + p.height}, Bgr(spec.door, 1.3),
               2);
    }
  } else if (style < 0.8) {  // a narrow vision panel
    const cv::Rect glass = leaf_box(leaf_w * 0.5 - 0.08, 1.25, 0.16, 0.55);
    cv::rectangle(img, glass, cv::Scalar(95, 85, 70), cv::FILLED);
    cv::line(img, glass.tl() + cv::Point(3, glass.height / 3),
             glass.tl() + cv::Point(glass.width - 3, 4), cv::Scalar(160, 150, 140), 2, cv::LINE_AA);
    cv::rectangle(img, glass, cv::Scalar(50, 50, 50), 2);
  }
  if (rng.Uniform() < 0.5) {  // kick plate
    const cv::Rect kick = leaf_box(0.0, 0.0, leaf_w, 0.22);
    cv::Mat k = img(kick & cv::Rect(0, 0, cols, rows));
    k.setTo(cv::Scalar(178, 176, 172));
    Grain(0.05, &rng, &k);
    cv::rectangle(img, kick, cv::Scalar(120, 120, 120), 1);
  }
  // Handle on one side, hinges on the other.
  const bool handle_left = rng.Uniform() < 0.5;
  const double hx = handle_left ? 0.07 : leaf_w - 0.07;
  const cv::Point rose(leaf.x + static_cast<int>(hx * ppm), w.Y(1.05));
  const int rr = std::max(2, static_cast<int>(0.028 * ppm));
  const int lever_len = static_cast<int>(0.13 * ppm) * (handle_left ? 1 : -1);
  const int lever_h = std::max(2, static_cast<int>(0.011 * ppm));
  cv::circle(img, rose + cv::Point(2, 2), rr, cv::Scalar(60, 60, 60), cv::FILLED, cv::LINE_AA);
  cv::circle(img, rose, rr, cv::Scalar(175, 175, 180), cv::FILLED, cv::LINE_AA);
  cv::rectangle(img,
                cv::Rect(cv::Point(rose.x, rose.y - lever_h + 2),
                         cv::Point(rose.x + lever_len, rose.y + lever_h + 2)),
                cv::Scalar(60, 60, 60), cv::FILLED);
  cv::rectangle(img,
                cv::Rect(cv::Point(rose.x, rose.y - lever_h),
                         cv::Point(rose.x + lever_len, rose.y + lever_h)),
                cv::Scalar(190, 190, 195), cv::FILLED);
  cv::line(img, {rose.x, rose.y - lever_h + 1}, {rose.x + lever_len, rose.y - lever_h + 1},
           cv::Scalar(240, 240, 240), 1);
  const cv::Point key(rose.x, w.Y(0.93));
  cv::circle(img, key, std::max(2, rr * 2 / 3), cv::Scalar(170, 170, 175), cv::FILLED, cv::LINE_AA);
  cv::line(img, key + cv::Point(0, -2), key + cv::Point(0, 3), cv::Scalar(20, 20, 20), 2);
  const int hinge_x = handle_left ? leaf.x + leaf.width - 3 : leaf.x;
  for (double z : {0.25, hd - 0.35}) {
    cv::rectangle(img, cv::Rect(hinge_x, w.Y(z + 0.1), 3, static_cast<int>(0.1 * ppm)),
                  cv::Scalar(110, 110, 115), cv::FILLED);
  }
  // Shadow gap under the door.
  img.rowRange(std::max(top, rows - 2), rows).setTo(cv::Scalar(35, 35, 35));
  return img;
}

cv::Mat MakeJambTexture(double depth_m, double door_height_m, double wall_height_m, double px_per_m,
                        Rgb frame, Rgb paint, uint64_t seed) {
  const int cols = std::max(2, static_cast<int>(std::lround(depth_m * px_per_m)));
  const int rows = std::max(2, static_cast<int>(std::lround(wall_height_m * px_per_m)));
  Rng rng(seed);
  cv::Mat img(rows, cols, CV_8UC3, Bgr(paint));
  const WallPx w{px_per_m, wall_height_m};
  const int top = std::clamp(w.Y(door_height_m), 0, rows);
  img.rowRange(top, rows).setTo(Bgr(frame));
  Grain(0.015, &rng, &img);
  return img;
}

}  // namespace signmap::sim
