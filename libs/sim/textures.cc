// Procedural textures. The wall textures exist mostly so that an ORB front
// end finds stable, unambiguous corners: paint alone is featureless, so walls
// get furniture (switches, posters, frames) at random but seeded positions.
#include "libs/sim/textures.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>

namespace signmap::sim {
namespace {

cv::Scalar Bgr(Rgb c, double gain = 1.0) {
  return cv::Scalar(std::min(255.0, c.b * gain), std::min(255.0, c.g * gain),
                    std::min(255.0, c.r * gain));
}

// Smooth value noise in [-1, 1] with lattice cells of `cell_px` pixels;
// periodic with the image size when `periodic` (sizes divisible by the cell).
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

// Maps wall coordinates (x along, z height, metres) to pixels.
struct WallPx {
  double ppm, height_m;
  int X(double x_m) const { return static_cast<int>(std::lround(x_m * ppm)); }
  int Y(double z_m) const { return static_cast<int>(std::lround((height_m - z_m) * ppm)); }
  cv::Rect Box(double x0, double z_bottom, double w, double h) const {
    return cv::Rect(cv::Point(X(x0), Y(z_bottom + h)), cv::Point(X(x0 + w), Y(z_bottom)));
  }
};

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
