// Painted walls (MakeWallTexture). The wall textures exist mostly so that an
// ORB front end finds stable, unambiguous corners: paint alone is
// featureless, so walls get furniture (switches, posters, frames) at random
// but seeded positions.
#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "libs/sim/texture_util.h"
#include "libs/sim/textures.h"

namespace signmap::sim {

using namespace texture_internal;  // NOLINT: internal helpers

namespace {

cv::Scalar RandomColor(Rng* rng, double lo, double hi) {
  return cv::Scalar(rng->Uniform(lo, hi), rng->Uniform(lo, hi), rng->Uniform(lo, hi));
}

void DrawSwitch(cv::Mat* img, const WallPx& w, double x, double z_bottom, bool socket) {
  const cv::Rect plate = w.Box(x, z_bottom, 0.08, 0.08);
  cv::rectangle(*img, plate + cv::Point(2, 2), cv::Scalar(150, 150, 150), cv::FILLED);
  cv::rectangle(*img, plate, cv::Scalar(240, 242, 242), cv::FILLED);
  cv::rectangle(*img, plate, cv::Scalar(185, 185, 185), 1);
  const cv::Point c(plate.x + plate.width / 2, plate.y + plate.height / 2);
  const int s = std::max(2, plate.width / 4);
  if (socket) {
    cv::circle(*img, c, s + 2, cv::Scalar(215, 215, 215), 1, cv::LINE_AA);
    cv::circle(*img, c + cv::Point(-s / 2, 0), std::max(1, s / 4), cv::Scalar(40, 40, 40), -1);
    cv::circle(*img, c + cv::Point(s / 2, 0), std::max(1, s / 4), cv::Scalar(40, 40, 40), -1);
  } else {
    cv::rectangle(*img, cv::Rect(c.x - s, c.y - s, 2 * s, 2 * s), cv::Scalar(205, 208, 208), 1);
    cv::line(*img, {c.x - s, c.y}, {c.x + s, c.y}, cv::Scalar(170, 170, 170), 1);
  }
}

void DrawPoster(cv::Mat* img, const WallPx& w, double x, double width, double height,
                double z_bottom, Rng* rng) {
  const cv::Rect outer = w.Box(x, z_bottom, width, height);
  cv::rectangle(*img, outer + cv::Point(2, 3), cv::Scalar(120, 120, 120), cv::FILLED);
  cv::rectangle(*img, outer, cv::Scalar(245, 245, 245), cv::FILLED);
  const int m = std::max(2, outer.width / 14);
  const cv::Rect inner(outer.x + m, outer.y + m, outer.width - 2 * m, outer.height - 2 * m);
  cv::rectangle(*img, inner, RandomColor(rng, 40, 230), cv::FILLED);
  const int blocks = rng->UniformInt(2, 5);
  for (int i = 0; i < blocks; ++i) {
    const int bw = rng->UniformInt(inner.width / 5, inner.width);
    const int bh = rng->UniformInt(inner.height / 8, inner.height / 2);
    const int bx = inner.x + rng->UniformInt(0, std::max(0, inner.width - bw));
    const int by = inner.y + rng->UniformInt(0, std::max(0, inner.height - bh));
    if (rng->Uniform() < 0.4) {
      cv::circle(*img, {bx + bw / 2, by + bh / 2}, std::min(bw, bh) / 2, RandomColor(rng, 20, 255),
                 cv::FILLED, cv::LINE_AA);
    } else {
      cv::rectangle(*img, cv::Rect(bx, by, bw, bh), RandomColor(rng, 20, 255), cv::FILLED);
    }
  }
  // Text-like bars near the bottom (unreadable on purpose: shapes, not words).
  const int bars = rng->UniformInt(2, 5);
  const int bar_h = std::max(2, inner.height / 24);
  for (int i = 0; i < bars; ++i) {
    const int y = inner.y + inner.height - (i + 1) * 2 * bar_h - bar_h;
    const int len = rng->UniformInt(inner.width / 3, inner.width - 2 * m);
    cv::rectangle(*img, cv::Rect(inner.x + m, y, len, bar_h), cv::Scalar(30, 30, 30), cv::FILLED);
  }
}

void DrawFrame(cv::Mat* img, const WallPx& w, double x, double width, double height,
               double z_bottom, Rng* rng) {
  const cv::Rect outer = w.Box(x, z_bottom, width, height);
  const cv::Scalar wood = rng->Uniform() < 0.5 ? cv::Scalar(30, 30, 30) : cv::Scalar(40, 70, 110);
  cv::rectangle(*img, outer + cv::Point(3, 3), cv::Scalar(110, 110, 110), cv::FILLED);
  cv::rectangle(*img, outer, wood, cv::FILLED);
  const int f = std::max(2, static_cast<int>(0.03 * w.ppm));
  const cv::Rect mat(outer.x + f, outer.y + f, outer.width - 2 * f, outer.height - 2 * f);
  cv::rectangle(*img, mat, cv::Scalar(235, 238, 238), cv::FILLED);
  const cv::Rect pic(mat.x + f, mat.y + f, mat.width - 2 * f, mat.height - 2 * f);
  if (pic.width < 4 || pic.height < 4) return;
  cv::Mat p = (*img)(pic);
  const cv::Scalar sky = RandomColor(rng, 120, 250), ground = RandomColor(rng, 30, 160);
  const int horizon = rng->UniformInt(p.rows / 3, 2 * p.rows / 3);
  p.rowRange(0, horizon).setTo(sky);
  p.rowRange(horizon, p.rows).setTo(ground);
  for (int i = 0, n = rng->UniformInt(3, 8); i < n; ++i) {
    const cv::Point c(rng->UniformInt(0, p.cols - 1), rng->UniformInt(0, p.rows - 1));
    const int r = rng->UniformInt(2, std::max(3, p.rows / 4));
    cv::circle(p, c, r, RandomColor(rng, 0, 255), cv::FILLED, cv::LINE_AA);
  }
}

void DrawNoticeBoard(cv::Mat* img, const WallPx& w, double x, double width, double height,
                     double z_bottom, Rng* rng) {
  const cv::Rect outer = w.Box(x, z_bottom, width, height);
  cv::rectangle(*img, outer, cv::Scalar(190, 192, 195), cv::FILLED);
  const int f = std::max(2, static_cast<int>(0.02 * w.ppm));
  const cv::Rect cork(outer.x + f, outer.y + f, outer.width - 2 * f, outer.height - 2 * f);
  cv::rectangle(*img, cork, cv::Scalar(80, 125, 165), cv::FILLED);
  cv::Mat roi = (*img)(cork & cv::Rect(0, 0, img->cols, img->rows));
  Grain(0.12, rng, &roi);
  for (int i = 0, n = rng->UniformInt(3, 7); i < n; ++i) {
    const int pw = rng->UniformInt(cork.width / 6, cork.width / 3);
    const int ph = static_cast<int>(pw * rng->Uniform(1.0, 1.5));
    const int px = cork.x + rng->UniformInt(0, std::max(0, cork.width - pw));
    const int py = cork.y + rng->UniformInt(0, std::max(0, cork.height - ph));
    const cv::Rect paper(px, py, pw, ph);
    cv::rectangle(*img, paper,
                  rng->Uniform() < 0.7 ? cv::Scalar(245, 248, 248) : RandomColor(rng, 150, 255),
                  cv::FILLED);
    for (int y = py + ph / 6; y < py + ph - 3; y += std::max(3, ph / 10)) {
      cv::line(*img, {px + 3, y}, {px + 3 + rng->UniformInt(pw / 3, std::max(pw / 3, pw - 6)), y},
               cv::Scalar(90, 90, 90), 1);
    }
    cv::circle(*img, {px + pw / 2, py + 2}, 2, RandomColor(rng, 0, 255), cv::FILLED);
  }
}

bool Overlaps(const std::vector<Interval>& keep_clear, double a, double b) {
  for (const Interval& k : keep_clear) {
    if (b > k.first && a < k.second) return true;
  }
  return false;
}

// Small wall-mounted items: thermostat, sanitiser dispenser, paper note,
// fire-alarm call point. Bright boxes with dark details: good ORB corners.
void DrawSmallItem(cv::Mat* img, const WallPx& w, double x, double z, int type, Rng* rng) {
  switch (type) {
    case 0: {  // thermostat
      const cv::Rect b = w.Box(x, z, 0.09, 0.12);
      cv::rectangle(*img, b + cv::Point(2, 2), cv::Scalar(140, 140, 140), cv::FILLED);
      cv::rectangle(*img, b, cv::Scalar(238, 240, 240), cv::FILLED);
      cv::rectangle(*img,
                    cv::Rect(b.x + b.width / 5, b.y + b.height / 5, 3 * b.width / 5, b.height / 4),
                    cv::Scalar(70, 80, 60), cv::FILLED);
      cv::circle(*img, {b.x + b.width / 2, b.y + 3 * b.height / 4}, std::max(1, b.width / 8),
                 cv::Scalar(150, 150, 150), cv::FILLED);
      break;
    }
    case 1: {  // sanitiser dispenser
      const cv::Rect b = w.Box(x, z, 0.12, 0.24);
      cv::rectangle(*img, b + cv::Point(3, 3), cv::Scalar(120, 120, 120), cv::FILLED);
      cv::rectangle(*img, b, cv::Scalar(235, 235, 232), cv::FILLED);
      cv::rectangle(*img,
                    cv::Rect(b.x + b.width / 4, b.y + b.height / 5, b.width / 2, b.height / 3),
                    cv::Scalar(120, 90, 40), cv::FILLED);
      cv::rectangle(*img,
                    cv::Rect(b.x + b.width / 3, b.y + 4 * b.height / 5, b.width / 3, b.height / 8),
                    cv::Scalar(60, 60, 60), cv::FILLED);
      break;
    }
    case 2: {  // a note or small sign, slightly rotated paper with lines
      const cv::Rect b = w.Box(x, z, 0.15, 0.21);
      const cv::Scalar paper =
          rng->Uniform() < 0.6 ? cv::Scalar(245, 248, 250) : RandomColor(rng, 150, 255);
      cv::rectangle(*img, b, paper, cv::FILLED);
      for (int y = b.y + b.height / 6; y < b.y + b.height - 3; y += std::max(3, b.height / 9)) {
        cv::line(*img, {b.x + 3, y}, {b.x + 3 + rng->UniformInt(b.width / 3, b.width - 6), y},
                 cv::Scalar(60, 60, 60), 1);
      }
      cv::rectangle(*img, cv::Rect(b.x + b.width / 3, b.y - 2, b.width / 3, 4),
                    cv::Scalar(190, 200, 200),
                    cv::FILLED);  // tape
      break;
    }
    default: {  // fire-alarm call point
      const cv::Rect b = w.Box(x, z, 0.09, 0.09);
      cv::rectangle(*img, b, cv::Scalar(30, 30, 200), cv::FILLED);
      cv::rectangle(*img,
                    cv::Rect(b.x + b.width / 4, b.y + b.height / 4, b.width / 2, b.height / 2),
                    cv::Scalar(235, 235, 235), cv::FILLED);
      cv::rectangle(*img, b, cv::Scalar(20, 20, 110), 1);
    }
  }
}

void FurnishWall(const WallTextureSpec& spec, const WallPx& w, Rng* rng, cv::Mat* img) {
  const double len = spec.length_m, h = spec.height_m;
  const cv::Rect all(0, 0, img->cols, img->rows);
  auto blend_mark = [&](const cv::Rect& area, const std::function<void(cv::Mat*)>& draw,
                        double alpha) {
    const cv::Rect box = area & all;
    if (box.empty()) return;
    cv::Mat roi = (*img)(box), mark = roi.clone();
    draw(&mark);
    cv::addWeighted(mark, alpha, roi, 1.0 - alpha, 0.0, roi);
  };
  // Scuffs low on the wall: trolleys, shoes, chairs.
  for (int i = 0, n = static_cast<int>(len * 3); i < n; ++i) {
    const double x = rng->Uniform(0, len), z = rng->Uniform(0.1, 0.9);
    const double l = rng->Uniform(0.02, 0.16), a = rng->Uniform(-0.6, 0.6);
    const cv::Point p0(w.X(x), w.Y(z)), p1(w.X(x + l * std::cos(a)), w.Y(z + l * std::sin(a)));
    cv::Rect box = cv::boundingRect(std::vector<cv::Point>{p0, p1});
    box -= cv::Point(3, 3);
    box += cv::Size(7, 7);
    const cv::Scalar ink = cv::Scalar::all(rng->Uniform(20, 90));
    const int thick = rng->UniformInt(1, 3);
    blend_mark(
        box,
        [&](cv::Mat* m) { cv::line(*m, p0 - box.tl(), p1 - box.tl(), ink, thick, cv::LINE_AA); },
        rng->Uniform(0.2, 0.55));
  }
  // Spots, fingerprints and small stains everywhere below 2 m: irregular
  // blobs of a few overlapping ellipses.
  for (int i = 0, n = static_cast<int>(len * 10); i < n; ++i) {
    const double x = rng->Uniform(0, len), z = rng->Uniform(0.1, std::min(2.0, h));
    const int r = std::max(1, static_cast<int>(rng->Uniform(0.004, 0.022) * w.ppm));
    const cv::Point c(w.X(x), w.Y(z));
    const cv::Rect box(c.x - 3 * r - 2, c.y - 3 * r - 2, 6 * r + 5, 6 * r + 5);
    const cv::Scalar ink =
        cv::Scalar(rng->Uniform(40, 110), rng->Uniform(50, 120), rng->Uniform(60, 130));
    const int parts = rng->UniformInt(1, 3);
    std::vector<std::pair<cv::Point, cv::Size>> blobs;
    for (int k = 0; k < parts; ++k) {
      blobs.push_back({c - box.tl() + cv::Point(rng->UniformInt(-r, r), rng->UniformInt(-r, r)),
                       cv::Size(std::max(1, static_cast<int>(r * rng->Uniform(0.5, 1.4))),
                                std::max(1, static_cast<int>(r * rng->Uniform(0.5, 1.4))))});
    }
    const double angle = rng->Uniform(0, 180);
    blend_mark(
        box,
        [&](cv::Mat* m) {
          for (const auto& [p, ax] : blobs)
            cv::ellipse(*m, p, ax, angle, 0, 360, ink, cv::FILLED, cv::LINE_AA);
        },
        rng->Uniform(0.12, 0.35));
  }
  // Plasterboard joints: faint vertical lines every 1.2 m.
  const double joint0 = rng->Uniform(0.0, 1.2);
  for (double jx = joint0; jx < len; jx += 1.2) {
    const int col = std::clamp(w.X(jx), 0, img->cols - 1);
    img->col(col) *= 0.93;
    if (col + 1 < img->cols) img->col(col + 1) *= 1.03;
  }
  // Some buildings have a dado rail.
  if (spec.dado_rail && h > 1.2) {
    const cv::Rect rail(0, w.Y(0.95), img->cols, std::max(2, static_cast<int>(0.04 * w.ppm)));
    (*img)(rail & all).setTo(cv::Scalar(150, 170, 190));
    img->row(std::clamp(rail.y, 0, img->rows - 1)) *= 1.2;
    img->row(std::clamp(rail.y + rail.height, 0, img->rows - 1)) *= 0.6;
  }
  // Wall furniture at random gaps: in any metre of wall there is usually something.
  double x = rng->Uniform(0.2, 1.0);
  while (x < len - 0.2) {
    const double kind = rng->Uniform();
    double width = 0.08, height = 0.08, z = 1.05;
    int type = 0;  // 0 switch, 1 socket, 2 poster, 3 frame, 4 notice board, 5 small item
    if (kind < 0.16) {
      type = 0;
    } else if (kind < 0.28) {
      type = 1, z = 0.3;
    } else if (kind < 0.48) {
      type = 2, width = rng->Uniform(0.42, 0.6), height = rng->Uniform(0.6, 0.85),
      z = rng->Uniform(1.0, 1.25);
    } else if (kind < 0.66) {
      type = 3, width = rng->Uniform(0.35, 0.8), height = rng->Uniform(0.3, 0.6),
      z = rng->Uniform(1.15, 1.45);
    } else if (kind < 0.74) {
      type = 4, width = rng->Uniform(0.8, 1.2), height = rng->Uniform(0.6, 0.85), z = 1.05;
    } else {
      type = 5, width = 0.15, height = 0.24, z = rng->Uniform(0.9, 1.5);
    }
    if (x + width > len - 0.05 || z + height > h - 0.1 ||
        Overlaps(spec.keep_clear, x - 0.08, x + width + 0.08)) {
      x += 0.2;
      continue;
    }
    switch (type) {
      case 0:
        DrawSwitch(img, w, x, z, false);
        break;
      case 1:
        DrawSwitch(img, w, x, z, true);
        break;
      case 2:
        DrawPoster(img, w, x, width, height, z, rng);
        break;
      case 3:
        DrawFrame(img, w, x, width, height, z, rng);
        break;
      case 4:
        DrawNoticeBoard(img, w, x, width, height, z, rng);
        break;
      default:
        DrawSmallItem(img, w, x, z, rng->UniformInt(0, 3), rng);
    }
    x += width + rng->Uniform(0.25, 1.6);
  }
}

}  // namespace

cv::Mat MakeWallTexture(const WallTextureSpec& spec) {
  const int cols = std::max(2, static_cast<int>(std::lround(spec.length_m * spec.px_per_m)));
  const int rows = std::max(2, static_cast<int>(std::lround(spec.height_m * spec.px_per_m)));
  Rng rng(spec.seed);
  cv::Mat img(rows, cols, CV_8UC3, Bgr(spec.paint));
  // Paint unevenness in two octaves, plus darkening into the floor and ceiling corners.
  cv::Mat mod = ValueNoise(rows, cols, 0.6 * spec.px_per_m, false, &rng) * 0.035 +
                ValueNoise(rows, cols, 0.08 * spec.px_per_m, false, &rng) * 0.015;
  for (int r = 0; r < rows; ++r) {
    const double z = spec.height_m - (r + 0.5) / spec.px_per_m;
    const float ao = static_cast<float>(-0.10 * std::exp(-(spec.height_m - z) / 0.18) -
                                        0.07 * std::exp(-z / 0.12));
    mod.row(r) += ao;
  }
  Modulate(mod, &img);
  Grain(0.012, &rng, &img);
  if (!spec.furnished) return img;

  const WallPx w{spec.px_per_m, spec.height_m};
  FurnishWall(spec, w, &rng, &img);
  // Skirting board with a lit top edge and a shadow line above it.
  const int sk_top = w.Y(0.09);
  if (sk_top > 2 && sk_top < rows) {
    img.rowRange(sk_top, rows).setTo(Bgr(spec.skirting));
    cv::Mat sk = img.rowRange(sk_top, rows);
    Grain(0.03, &rng, &sk);
    img.row(sk_top).setTo(Bgr(spec.skirting, 1.45));
    cv::Mat shadow = img.row(sk_top - 1);
    shadow *= 0.8;
  }
  return img;
}

}  // namespace signmap::sim
