#include "tools/train_textdet/textdet_dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace signmap::textdet {

absl::StatusOr<std::vector<AnnotatedFrame>> ReadFrameList(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open frame list ", path));
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<AnnotatedFrame> frames;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const absl::string_view text = absl::StripAsciiWhitespace(line);
    if (text.empty() || text[0] == '#') continue;
    std::vector<absl::string_view> tokens =
        absl::StrSplit(text, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if ((tokens.size() - 1) % 8 != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, " line ", number, ": ", tokens.size() - 1,
                       " numbers after the path, expected 8 per quad"));
    }
    AnnotatedFrame frame;
    const std::filesystem::path image{std::string(tokens[0])};
    frame.image_path = image.is_absolute() ? image.string() : (dir / image).string();
    for (size_t t = 1; t < tokens.size(); t += 8) {
      Quad quad;
      for (int k = 0; k < 8; ++k) {
        float v;
        if (!absl::SimpleAtof(tokens[t + k], &v) || !std::isfinite(v)) {
          return absl::InvalidArgumentError(
              absl::StrCat(path, " line ", number, ": \"", tokens[t + k], "\" is not a number"));
        }
        (k % 2 == 0 ? quad[k / 2].x : quad[k / 2].y) = v;
      }
      frame.quads.push_back(quad);
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

absl::Status WriteFrameList(const std::string& path, const std::vector<AnnotatedFrame>& frames) {
  std::ofstream out(path);
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  out << "# signmap text-detection frames: <image> then 8 numbers (TL TR BR BL x y) per line "
         "quad\n";
  for (const AnnotatedFrame& f : frames) {
    out << f.image_path;
    for (const Quad& q : f.quads) {
      for (const cv::Point2f& p : q) out << ' ' << p.x << ' ' << p.y;
    }
    out << '\n';
  }
  return out ? absl::OkStatus() : absl::InternalError(absl::StrCat("error writing ", path));
}

namespace {

const char* const kNames[] = {"Dr. Anna Weber", "John Smith",   "Prof. Maria Garcia",
                              "Meeting Room",   "Dr. Wei Chen", "Lisa Mueller",
                              "Printer Room",   "Kitchen",      "Robotics Lab",
                              "Server Room",    "Tom Becker",   "Dr. Sara Rossi",
                              "Office",         "Lab 2",        "Julia Novak"};
const char* const kFonts[] = {"DejaVuSans-Bold.ttf", "DejaVuSans.ttf", "DejaVuSerif.ttf",
                              "DejaVuSansCondensed.ttf", "DejaVuSerif-Bold.ttf"};

cv::Scalar Jitter(cv::RNG& rng, cv::Scalar base, double amount) {
  for (int c = 0; c < 3; ++c)
    base[c] = std::clamp(base[c] + rng.uniform(-amount, amount), 0.0, 255.0);
  return base;
}

// A wall: base colour, blotches, grain; optionally a door with its edge,
// handle and skirting; a poster and a light switch as text-like distractors.
cv::Mat RenderWall(cv::RNG& rng, cv::Size size) {
  const cv::Scalar base = Jitter(rng, cv::Scalar(160, 175, 185), 40);
  cv::Mat wall_f(size, CV_32FC3, base);
  cv::Mat blotch(size.height / 16 + 1, size.width / 16 + 1, CV_32FC3);
  rng.fill(blotch, cv::RNG::NORMAL, 0, rng.uniform(4.0, 20.0));
  cv::resize(blotch, blotch, size, 0, 0, cv::INTER_CUBIC);
  cv::Mat grain(size, CV_32FC3);
  rng.fill(grain, cv::RNG::NORMAL, 0, rng.uniform(2.0, 8.0));
  wall_f += blotch + grain;
  cv::Mat wall;
  wall_f.convertTo(wall, CV_8UC3);
  if (rng.uniform(0, 3) > 0) {  // a door (wood) on the left or right
    const int w = rng.uniform(size.width / 5, size.width / 3);
    const int x = rng.uniform(0, 2) ? rng.uniform(-w / 2, size.width / 6)
                                    : size.width - w + rng.uniform(0, w / 2);
    const cv::Scalar wood = Jitter(rng, cv::Scalar(60, 95, 140), 30);
    cv::rectangle(wall, cv::Rect(x, 0, w, size.height), wood, cv::FILLED);
    for (int k = 0; k < 12; ++k) {  // grain lines (long edges)
      const int gx = x + rng.uniform(0, w);
      cv::line(wall, {gx, 0}, {gx + rng.uniform(-6, 6), size.height}, Jitter(rng, wood, 15), 1);
    }
    cv::rectangle(wall, cv::Rect(x - 8, 0, 8, size.height),
                  Jitter(rng, cv::Scalar(200, 200, 200), 40),
                  cv::FILLED);  // frame
    const cv::Point handle(x + (x < size.width / 2 ? w - 30 : 20), size.height * 3 / 5);
    cv::rectangle(wall, cv::Rect(handle.x, handle.y, 14, 40), cv::Scalar(170, 170, 175),
                  cv::FILLED);
    cv::rectangle(wall, cv::Rect(handle.x - 25, handle.y + 8, 40, 8), cv::Scalar(190, 190, 195),
                  cv::FILLED);
  }
  if (rng.uniform(0, 2)) {  // skirting
    const int h = rng.uniform(15, 45);
    cv::rectangle(wall, cv::Rect(0, size.height - h, size.width, h),
                  Jitter(rng, cv::Scalar(70, 75, 80), 30), cv::FILLED);
  }
  if (rng.uniform(0, 3) == 0) {  // striped poster / pin board
    const cv::Rect r(rng.uniform(0, size.width - 120), rng.uniform(0, size.height - 160),
                     rng.uniform(60, 120), rng.uniform(80, 160));
    cv::rectangle(wall, r, Jitter(rng, cv::Scalar(120, 140, 160), 100), cv::FILLED);
    for (int y = r.y + 5; y < r.y + r.height; y += rng.uniform(6, 20)) {
      cv::line(wall, {r.x + 4, y}, {r.x + r.width - 4, y}, Jitter(rng, cv::Scalar(80, 80, 80), 80),
               rng.uniform(1, 4));
    }
  }
  if (rng.uniform(0, 2)) {  // light switch
    const cv::Point p(rng.uniform(0, size.width - 40),
                      rng.uniform(size.height / 3, size.height - 60));
    cv::rectangle(wall, cv::Rect(p.x, p.y, 30, 30), cv::Scalar(235, 235, 235), cv::FILLED);
    cv::rectangle(wall, cv::Rect(p.x, p.y, 30, 30), cv::Scalar(150, 150, 150), 1);
    cv::rectangle(wall, cv::Rect(p.x + 11, p.y + 8, 8, 14), cv::Scalar(210, 210, 210), cv::FILLED);
  }
  return wall;
}

}  // namespace

SyntheticFrame RenderSyntheticFrame(uint64_t seed, const SyntheticFrameOptions& options) {
  cv::RNG rng(seed * 7919 + 17);
  const cv::Size size(options.width_px, options.height_px);
  SyntheticFrame frame;
  frame.bgr = RenderWall(rng, size);

  // Plate content.
  std::vector<std::string> lines = {std::to_string(rng.uniform(100, 999))};
  if (rng.uniform(0, 4) == 0) lines[0] = "Room " + lines[0];
  if (rng.uniform(0, 3) > 0) lines.push_back(kNames[rng.uniform(0, 15)]);
  const int number_h = rng.uniform(12, 52);
  const double name_ratio = rng.uniform(0.45, 0.75);
  const bool dark_text = rng.uniform(0, 5) > 0;
  const cv::Scalar plate_bg = dark_text ? Jitter(rng, cv::Scalar(230, 232, 235), 25)
                                        : Jitter(rng, cv::Scalar(70, 60, 50), 50);
  const cv::Scalar ink = dark_text ? Jitter(rng, cv::Scalar(30, 30, 30), 30)
                                   : Jitter(rng, cv::Scalar(235, 235, 235), 20);
  cv::Ptr<cv::freetype::FreeType2> ft = cv::freetype::createFreeType2();
  ft->loadFontData(options.font_dir + kFonts[rng.uniform(0, 5)], 0);

  std::vector<int> heights;
  std::vector<cv::Size> sizes;
  int block_w = 0, block_h = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int h = i == 0 ? number_h : std::max(9, static_cast<int>(number_h * name_ratio));
    int baseline = 0;
    const cv::Size ts = ft->getTextSize(lines[i], h, -1, &baseline);
    heights.push_back(h);
    sizes.push_back(ts);
    block_w = std::max(block_w, ts.width);
    block_h += h + h / 3;
  }
  const int margin = std::max(6, number_h / 2);
  const cv::Size plate_size(std::min(block_w + 2 * margin, size.width - 20),
                            std::min(block_h + 2 * margin, size.height - 20));
  cv::Mat plate(plate_size, CV_8UC3, plate_bg);
  cv::Mat mask_all = cv::Mat::zeros(plate_size, CV_8UC3);
  std::vector<cv::Rect> line_boxes;
  int y = margin;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int x = (plate_size.width - sizes[i].width) / 2;
    const cv::Point org(x, y + heights[i]);
    cv::Mat mask = cv::Mat::zeros(plate_size, CV_8UC3);
    ft->putText(mask, lines[i], org, heights[i], cv::Scalar::all(255), -1, cv::LINE_AA, true);
    ft->putText(plate, lines[i], org, heights[i], ink, -1, cv::LINE_AA, true);
    cv::Mat grey;
    cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
    const cv::Rect box = cv::boundingRect(grey > 64);
    if (!box.empty()) line_boxes.push_back(box);
    y += heights[i] + heights[i] / 3;
  }
  if (rng.uniform(0, 4) > 0) {
    cv::rectangle(plate, cv::Rect({0, 0}, plate_size), Jitter(rng, cv::Scalar(60, 60, 60), 40),
                  std::max(2, number_h / 8));
  }

  // Place with rotation and mild perspective.
  const float pw = plate_size.width, ph = plate_size.height;
  const cv::Point2f origin(rng.uniform(5.0f, std::max(6.0f, size.width - pw - 5)),
                           rng.uniform(5.0f, std::max(6.0f, size.height - ph - 5)));
  const float jitter = 0.04f * std::min(pw, ph);
  std::vector<cv::Point2f> src = {{0, 0}, {pw, 0}, {pw, ph}, {0, ph}};
  std::vector<cv::Point2f> dst;
  const double angle = rng.uniform(-6.0, 6.0) * CV_PI / 180;
  const cv::Point2f c(pw / 2, ph / 2);
  for (const cv::Point2f& p : src) {
    const cv::Point2f d = p - c;
    const cv::Point2f r(d.x * std::cos(angle) - d.y * std::sin(angle),
                        d.x * std::sin(angle) + d.y * std::cos(angle));
    dst.push_back(r + c + origin +
                  cv::Point2f(rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter)));
  }
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat warped, alpha;
  cv::warpPerspective(plate, warped, H, size, cv::INTER_LINEAR);
  cv::warpPerspective(cv::Mat(plate_size, CV_8U, cv::Scalar(255)), alpha, H, size,
                      cv::INTER_LINEAR);
  warped.copyTo(frame.bgr, alpha > 127);
  for (int k = 0; k < 4; ++k) frame.plate[k] = dst[k];
  for (const cv::Rect& b : line_boxes) {
    std::vector<cv::Point2f> q = {cv::Point2f(b.x, b.y), cv::Point2f(b.x + b.width, b.y),
                                  cv::Point2f(b.x + b.width, b.y + b.height),
                                  cv::Point2f(b.x, b.y + b.height)};
    cv::perspectiveTransform(q, q, H);
    frame.lines.push_back({q[0], q[1], q[2], q[3]});
  }

  // Camera: blur, exposure, noise.
  const double sigma = rng.uniform(0.3, 1.4);
  cv::GaussianBlur(frame.bgr, frame.bgr, cv::Size(0, 0), sigma);
  cv::Mat f;
  frame.bgr.convertTo(f, CV_32FC3, rng.uniform(0.75, 1.15), rng.uniform(-15.0, 15.0));
  cv::Mat noise(size, CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, rng.uniform(1.0, 6.0));
  cv::Mat(f + noise).convertTo(frame.bgr, CV_8UC3);
  return frame;
}

}  // namespace signmap::textdet
