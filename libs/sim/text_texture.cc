// Text textures. FreeType's reported text sizes do not match the drawn ink
// exactly (and its origin convention is the baseline), so every line is drawn
// into a scratch image first and placed by its measured ink box: that is what
// makes the text truly centred on the plate.
#include "libs/sim/text_texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace signmap::sim {
namespace {

cv::Scalar Bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

// A line drawn white on black and cropped to its ink: channel 0 is coverage.
cv::Mat DrawLineMask(cv::freetype::FreeType2* font, const std::string& text, int font_px) {
  int baseline = 0;
  const cv::Size size = font->getTextSize(text, font_px, -1, &baseline);
  const int pad = font_px / 2 + 4;
  cv::Mat canvas(size.height + baseline + 2 * pad, size.width + 2 * pad, CV_8UC3,
                 cv::Scalar::all(0));
  font->putText(canvas, text, cv::Point(pad, pad + size.height), font_px, cv::Scalar::all(255), -1,
                cv::LINE_AA, true);
  cv::Mat mask;
  cv::extractChannel(canvas, mask, 0);
  const cv::Rect ink = cv::boundingRect(mask);
  if (ink.empty()) return cv::Mat();
  return mask(ink).clone();
}

}  // namespace

std::vector<std::string> DefaultFontDirs() {
  return {"/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/truetype",
          "/usr/share/fonts/opentype", "/usr/local/share/fonts", "/usr/share/fonts"};
}

absl::StatusOr<cv::freetype::FreeType2*> FontLibrary::Get(const std::string& stem) {
  auto it = fonts_.find(stem);
  if (it != fonts_.end()) return it->second.get();
  for (const std::string& dir : dirs_) {
    for (const char* ext : {".ttf", ".otf"}) {
      const std::string path = absl::StrCat(dir, "/", stem, ext);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec)) continue;
      try {
        cv::Ptr<cv::freetype::FreeType2> font = cv::freetype::createFreeType2();
        font->loadFontData(path, 0);
        return (fonts_[stem] = font).get();
      } catch (const cv::Exception& e) {
        return absl::InternalError(absl::StrCat("font '", path, "': ", e.what()));
      }
    }
  }
  return absl::NotFoundError(
      absl::StrCat("font '", stem, "' not found in [", absl::StrJoin(dirs_, ", "), "]"));
}

absl::StatusOr<cv::Mat> MakeTextTexture(const std::vector<std::string>& lines,
                                        const TextStyle& style, double width_m, double height_m,
                                        double px_per_m, FontLibrary* fonts) {
  if (!(width_m > 0) || !(height_m > 0) || !(px_per_m > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("text texture size must be > 0 (got ", width_m, " x ", height_m, " m)"));
  }
  const int cols = std::max(8, static_cast<int>(std::lround(width_m * px_per_m)));
  const int rows = std::max(8, static_cast<int>(std::lround(height_m * px_per_m)));
  cv::Mat img(rows, cols, CV_8UC3, Bgr(style.background));
  const int border = static_cast<int>(std::lround(std::max(0.0, style.border_m) * px_per_m));
  if (border > 0) {
    cv::rectangle(img, cv::Rect(0, 0, cols, rows), Bgr(style.border), 2 * border);
  }

  std::vector<std::string> text;
  for (const std::string& l : lines) {
    if (!l.empty()) text.push_back(l);
  }
  if (text.empty()) return img;
  cv::freetype::FreeType2* font = nullptr;
  {
    absl::StatusOr<cv::freetype::FreeType2*> f = fonts->Get(style.font);
    if (!f.ok()) return f.status();
    font = *f;
  }

  // Fit: measure every line at a reference size, then scale the block (line
  // heights relative to the first, gaps of a quarter line) into the margin.
  const double margin = border + 0.09 * std::min(cols, rows);
  const double avail_w = cols - 2 * margin, avail_h = rows - 2 * margin;
  if (avail_w < 4 || avail_h < 4) return img;
  const int kRefPx = 120;
  std::vector<double> rel(text.size(), text.size() > 1 ? 0.55 : 1.0);
  rel[0] = 1.0;
  std::vector<cv::Mat> ref(text.size());
  double block_w = 0, block_h = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    ref[i] = DrawLineMask(font, text[i], static_cast<int>(kRefPx * rel[i]));
    if (ref[i].empty()) continue;
    block_w = std::max(block_w, static_cast<double>(ref[i].cols));
    block_h += static_cast<double>(kRefPx * rel[i]) * 0.78;  // cap height, not ink, for spacing
    if (i > 0) block_h += 0.3 * kRefPx * rel[i];
  }
  if (block_w <= 0) return img;
  double scale = std::min(avail_w / block_w, avail_h / block_h);
  // Single short lines (room numbers) should not become taller than the plate
  // design allows: cap the cap height at 55 % of the plate.
  scale = std::min(scale, 0.55 * rows / (0.78 * kRefPx));

  std::vector<cv::Mat> masks(text.size());
  std::vector<int> heights(text.size());
  for (int attempt = 0; attempt < 8; ++attempt) {
    int total_h = 0, max_w = 0;
    for (size_t i = 0; i < text.size(); ++i) {
      masks[i] =
          DrawLineMask(font, text[i], std::max(4, static_cast<int>(kRefPx * rel[i] * scale)));
      heights[i] = static_cast<int>(std::lround(kRefPx * rel[i] * scale * 0.78));
      max_w = std::max(max_w, masks[i].cols);
      total_h += heights[i] + (i > 0 ? static_cast<int>(0.3 * kRefPx * rel[i] * scale) : 0);
    }
    if (max_w <= avail_w && total_h <= avail_h) break;
    scale *= 0.93;
  }

  // Lay the lines out on their cap-height boxes; a line's ink is centred
  // horizontally and aligned to the box bottom (descenders hang below).
  int total_h = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    total_h += heights[i] + (i > 0 ? static_cast<int>(0.3 * kRefPx * rel[i] * scale) : 0);
  }
  double y = 0.5 * (rows - total_h);
  const cv::Vec3f fg(style.text_color.b, style.text_color.g, style.text_color.r);
  for (size_t i = 0; i < text.size(); ++i) {
    if (i > 0) y += 0.3 * kRefPx * rel[i] * scale;
    const cv::Mat& m = masks[i];
    if (m.empty()) continue;
    const int x0 = static_cast<int>(std::lround(0.5 * (cols - m.cols)));
    // Digits and capitals fill the cap box; lower-case descenders go below.
    const int y0 = static_cast<int>(std::lround(y + heights[i] - std::min(m.rows, heights[i])));
    for (int r = 0; r < m.rows; ++r) {
      const int yy = y0 + r;
      if (yy < 0 || yy >= rows) continue;
      const uint8_t* a = m.ptr<uint8_t>(r);
      cv::Vec3b* p = img.ptr<cv::Vec3b>(yy);
      for (int c = 0; c < m.cols; ++c) {
        const int xx = x0 + c;
        if (xx < 0 || xx >= cols || a[c] == 0) continue;
        const float t = a[c] / 255.0f;
        for (int k = 0; k < 3; ++k) {
          p[xx][k] = cv::saturate_cast<uint8_t>(p[xx][k] * (1 - t) + fg[k] * t);
        }
      }
    }
    y += heights[i];
  }
  return img;
}

}  // namespace signmap::sim
