#include "libs/ocr/ocr_test_util.h"

#include <cmath>
#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>

namespace signmap::ocr::testing {
namespace {

cv::Ptr<cv::freetype::FreeType2> LoadFont(const std::string& file) {
  cv::Ptr<cv::freetype::FreeType2> ft = cv::freetype::createFreeType2();
  ft->loadFontData(std::string(kDejaVuDir) + file, 0);
  return ft;
}

// Draws `text` with its baseline-left at `org` on `image` and returns the
// tight box of the drawn glyph pixels (measured on a mask, which is exact).
cv::Rect DrawText(cv::Mat& image, cv::freetype::FreeType2& ft, const std::string& text,
                  cv::Point org, int height, const cv::Scalar& color) {
  cv::Mat mask = cv::Mat::zeros(image.size(), CV_8UC3);  // FreeType2 draws on BGR only
  ft.putText(mask, text, org, height, cv::Scalar::all(255), -1, cv::LINE_AA, true);
  ft.putText(image, text, org, height, color, -1, cv::LINE_AA, true);
  cv::Mat grey;
  cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
  return cv::boundingRect(grey > 64);
}

std::array<cv::Point2f, 4> Corners(const cv::Rect& r) {
  return {cv::Point2f(r.x, r.y), cv::Point2f(r.x + r.width, r.y),
          cv::Point2f(r.x + r.width, r.y + r.height), cv::Point2f(r.x, r.y + r.height)};
}

}  // namespace

RenderedScene RenderDoorplateScene(double rotation_deg, unsigned seed) {
  cv::RNG rng(seed);
  const cv::Size size(640, 480);
  // Wall: beige with blotchy low-frequency texture and fine grain.
  cv::Mat wall(size, CV_8UC3, cv::Scalar(150, 170, 185));
  cv::Mat blotch(size.height / 16, size.width / 16, CV_32FC3);
  rng.fill(blotch, cv::RNG::NORMAL, 0, 18);
  cv::resize(blotch, blotch, size, 0, 0, cv::INTER_CUBIC);
  cv::Mat grain(size, CV_32FC3);
  rng.fill(grain, cv::RNG::NORMAL, 0, 6);
  cv::Mat wall_f;
  wall.convertTo(wall_f, CV_32FC3);
  wall_f += blotch + grain;
  // A door frame edge and a skirting line as distractor structure.
  cv::rectangle(wall_f, cv::Rect(40, 0, 18, 480), cv::Scalar(90, 100, 110), cv::FILLED);
  cv::rectangle(wall_f, cv::Rect(0, 440, 640, 40), cv::Scalar(70, 75, 80), cv::FILLED);
  wall_f.convertTo(wall, CV_8UC3);

  // Plate: off-white with a grey border and a slight shadow.
  const cv::Rect plate(150, 140, 340, 170);
  cv::rectangle(wall, plate + cv::Point(4, 5), cv::Scalar(95, 105, 115), cv::FILLED);
  cv::rectangle(wall, plate, cv::Scalar(228, 232, 235), cv::FILLED);
  cv::rectangle(wall, plate, cv::Scalar(120, 120, 120), 3);

  RenderedScene scene;
  cv::Ptr<cv::freetype::FreeType2> bold = LoadFont("DejaVuSans-Bold.ttf");
  cv::Ptr<cv::freetype::FreeType2> regular = LoadFont("DejaVuSans.ttf");
  const cv::Rect room = DrawText(wall, *bold, "Room 512", {190, 210}, 48, cv::Scalar(40, 35, 30));
  const cv::Rect name =
      DrawText(wall, *regular, "Dr. Anna Weber", {180, 270}, 32, cv::Scalar(45, 40, 35));
  scene.lines.push_back({"Room 512", Corners(room)});
  scene.lines.push_back({"Dr. Anna Weber", Corners(name)});

  // Rotate the whole view (camera roll), then blur and add noise.
  const cv::Point2f centre(size.width / 2.0f, size.height / 2.0f);
  const cv::Mat R = cv::getRotationMatrix2D(centre, rotation_deg, 1.0);
  cv::warpAffine(wall, scene.bgr, R, size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  for (RenderedLine& line : scene.lines) {
    std::vector<cv::Point2f> pts(line.quad_px.begin(), line.quad_px.end());
    cv::transform(pts, pts, R);
    std::copy(pts.begin(), pts.end(), line.quad_px.begin());
  }
  cv::GaussianBlur(scene.bgr, scene.bgr, cv::Size(3, 3), 0.7);
  cv::Mat noise(size, CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  cv::Mat noisy;
  scene.bgr.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(scene.bgr, CV_8UC3);
  return scene;
}

cv::Mat RenderLineCrop(const std::string& text, int text_height_px, const std::string& font_file) {
  cv::Ptr<cv::freetype::FreeType2> ft = LoadFont(font_file);
  int baseline = 0;
  const cv::Size ts = ft->getTextSize(text, text_height_px, -1, &baseline);
  const int margin = text_height_px / 4;
  cv::Mat crop(ts.height + baseline + 2 * margin, ts.width + 2 * margin, CV_8UC3,
               cv::Scalar(225, 228, 230));
  ft->putText(crop, text, cv::Point(margin, margin + ts.height), text_height_px,
              cv::Scalar(35, 30, 30), -1, cv::LINE_AA, true);
  return crop;
}

double QuadIoU(const std::array<cv::Point2f, 4>& a, const std::array<cv::Point2f, 4>& b) {
  const std::vector<cv::Point2f> pa(a.begin(), a.end());
  const std::vector<cv::Point2f> pb(b.begin(), b.end());
  std::vector<cv::Point2f> inter;
  const double i = cv::intersectConvexConvex(pa, pb, inter, true);
  const double u = std::fabs(cv::contourArea(pa)) + std::fabs(cv::contourArea(pb)) - i;
  return u > 0 ? i / u : 0.0;
}

}  // namespace signmap::ocr::testing
