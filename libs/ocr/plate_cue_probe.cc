// plate_cue_probe: a developer tool for DETECTION misses of the DB detector
// on the evaluation's door-area frames (`signmap eval ocr` renders the same
// frames for a seed). For each chosen frame it prints the target plate and
// number line (truth), the first-pass DB boxes (480x352, no second look),
// the doorplate cues of each adaptive constant the second look uses, the
// light plates (FindLightPlates) with their ink lines (PlateInkLines), DB on
// an upscaled window around the true plate, and the service detector's
// final boxes, each with its IoU against the true number line; an overlay
// goes to <out>/cues_s<seed>_f<frame>.png.
//
//   plate_cue_probe --seed 3 --frames 28,52,302 [--out /tmp/cues]
//   plate_cue_probe --images a.jpg,b.jpg      (real photos: boxes, cues)
//   plate_cue_probe --seed 2 --compare_all 348 (boxes added by the change)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/db_detector.h"
#include "libs/ocr/doorplate_detector.h"
#include "libs/ocr/model_paths.h"

namespace signmap::ocr {
namespace {

cv::Rect2f Bounds(const std::array<cv::Point2f, 4>& q) {
  return cv::boundingRect(std::vector<cv::Point2f>(q.begin(), q.end()));
}

double IoU(const std::array<cv::Point2f, 4>& a, const std::array<cv::Point2f, 4>& b) {
  const cv::Rect2f ra = Bounds(a), rb = Bounds(b);
  const float inter = (ra & rb).area();
  return inter / std::max(1e-6f, ra.area() + rb.area() - inter);
}

void Print(const char* what, const std::vector<TextRegion>& regions,
           const std::array<cv::Point2f, 4>& line, cv::Mat* overlay, const cv::Scalar& colour) {
  std::printf("  %s: %zu\n", what, regions.size());
  for (const TextRegion& r : regions) {
    const cv::Rect2f b = Bounds(r.quad_px);
    std::printf("    (%.0f,%.0f) %.0fx%.0f score %.2f iou-line %.2f\n", b.x, b.y, b.width,
                b.height, r.score, IoU(r.quad_px, line));
    if (overlay != nullptr) {
      std::vector<cv::Point> poly;
      for (const cv::Point2f& p : r.quad_px) poly.push_back(p);
      cv::polylines(*overlay, poly, true, colour, 1);
    }
  }
}

// Per plate: interior chroma and the ink lines found in it.
void DescribePlates(const cv::Mat& bgr, const std::vector<TextRegion>& plates) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  for (const TextRegion& p : plates) {
    auto lines = PlateInkLines(grey, p.quad_px, DbSecondLookOptions().plate_ink);
    std::printf("      plate at (%.0f,%.0f): chroma %.1f, %zu ink lines", Bounds(p.quad_px).x,
                Bounds(p.quad_px).y, QuadChroma(bgr, p.quad_px), lines.ok() ? lines->size() : 0);
    if (lines.ok()) {
      for (const TextRegion& l : *lines) {
        const cv::Rect2f b = Bounds(l.quad_px);
        std::printf(" [%.0fx%.0f ink %.2f]", b.width, b.height, l.score);
      }
    }
    std::printf("\n");
  }
}

void DescribeContours(const cv::Mat& mask, const cv::Rect& near) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  for (const auto& c : contours) {
    const cv::Rect b = cv::boundingRect(c);
    if ((b & near).area() < 0.5 * b.area() || b.area() < 100) continue;
    std::vector<cv::Point> poly;
    cv::approxPolyDP(c, poly, 0.03 * cv::arcLength(c, true), true);
    const cv::RotatedRect rr = cv::minAreaRect(c);
    std::printf("      contour (%d,%d) %dx%d n=%zu poly=%zu convex=%d area=%.0f rect %.0fx%.0f "
                "rectangularity %.2f\n",
                b.x, b.y, b.width, b.height, c.size(), poly.size(),
                poly.size() >= 3 ? static_cast<int>(cv::isContourConvex(poly)) : 0,
                cv::contourArea(c), rr.size.width, rr.size.height,
                cv::contourArea(c) / std::max(1.0f, rr.size.area()));
  }
}

void ProbeDoorplate(const cv::Mat& bgr, const cv::Rect& near, const DoorplateDetectorOptions& o,
                    const std::vector<double>& constants, const std::string& out,
                    const std::string& tag) {
  cv::Mat ycrcb, grey, colour;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::inRange(ycrcb, cv::Scalar(o.y_min, o.cr_min, o.cb_min),
              cv::Scalar(o.y_max, o.cr_max, o.cb_max), colour);
  cv::Scalar m, sd;
  cv::meanStdDev(ycrcb(near), m, sd);
  std::printf("    near plate YCrCb mean %.0f %.0f %.0f\n", m[0], m[1], m[2]);
  for (const double c : constants) {
    cv::Mat dark, mask;
    cv::adaptiveThreshold(grey, dark, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV,
                          o.adaptive_block_px, c);
    cv::bitwise_and(colour, dark, mask);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.close_px, o.close_px)));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.open_px, o.open_px)));
    std::printf("    doorplate mask c=%.0f:\n", c);
    DescribeContours(mask, near);
    cv::Mat crop;
    cv::resize(mask(near), crop, cv::Size(), 6, 6, cv::INTER_NEAREST);
    cv::imwrite(absl::StrCat(out, "/dmask_s", tag, "_c", c, ".png"), crop);
  }
}

void ProbeLight(const cv::Mat& bgr, const cv::Rect& near, const LightPlateOptions& o,
                const std::string& out, const std::string& tag) {
  cv::Mat grey, background, diff;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::blur(grey, background, cv::Size(o.background_block_px, o.background_block_px),
           cv::Point(-1, -1), cv::BORDER_REPLICATE);
  cv::subtract(grey, background, diff, cv::noArray(), CV_16S);
  cv::Mat light = diff > o.min_contrast;
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::morphologyEx(light, light, cv::MORPH_OPEN, k3);
  cv::morphologyEx(light, light, cv::MORPH_CLOSE, k3);
  cv::morphologyEx(light, light, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, o.bridge_px)));
  cv::morphologyEx(light, light, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.spur_px, 1)));
  std::printf("    light mask:\n");
  DescribeContours(light, near);
  cv::Mat crop;
  cv::resize(light(near), crop, cv::Size(), 6, 6, cv::INTER_NEAREST);
  cv::imwrite(absl::StrCat(out, "/lmask_s", tag, ".png"), crop);
}

absl::StatusOr<std::unique_ptr<DbDetector>> Make(int w, int h, bool second_look) {
  DbDetectorOptions o;
  o.input_width_px = w;
  o.input_height_px = h;
  o.second_look.enabled = second_look;
  return DbDetector::Create(JoinModelPath(ResolveModelDir(), kPpocrDetModelFile), o);
}

// Real photos: the service detector's boxes and the light plates with
// their chroma (no truth).
int ProbeImages(const std::vector<std::string>& paths) {
  cv::setNumThreads(1);
  auto service = Make(480, 352, true);
  if (!service.ok()) return 1;
  const std::array<cv::Point2f, 4> none{};
  for (const std::string& path : paths) {
    const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
    if (bgr.empty()) return 1;
    std::printf("%s %dx%d\n", path.c_str(), bgr.cols, bgr.rows);
    auto boxes = (*service)->Detect(bgr);
    if (boxes.ok()) Print("service detector", *boxes, none, nullptr, {});
    for (const double c : DbSecondLookOptions().plate_adaptive_c) {
      DoorplateDetectorOptions o = DbSecondLookOptions().doorplate;
      o.adaptive_c = c;
      auto d = DoorplateDetector::Create(o);
      auto plates = (*d)->Detect(bgr);
      if (plates.ok()) Print(absl::StrCat("doorplate c=", c).c_str(), *plates, none, nullptr, {});
      if (plates.ok()) DescribePlates(bgr, *plates);
    }
    LightPlateOptions any_chroma = DbSecondLookOptions().light_plate;
    any_chroma.max_chroma = 255.0;
    auto lights = FindLightPlates(bgr, any_chroma);
    if (!lights.ok()) continue;
    for (const TextRegion& r : *lights) {
      std::printf("    light plate without the chroma check at (%.0f,%.0f) %.0fx%.0f: chroma %.1f\n",
                  Bounds(r.quad_px).x, Bounds(r.quad_px).y, Bounds(r.quad_px).width,
                  Bounds(r.quad_px).height, QuadChroma(bgr, r.quad_px));
    }
  }
  return 0;
}

// Every frame of a seed: the service detector against the one before the
// light-plate protrusion trim (trim_fraction 0); prints each frame whose
// boxes differ (number or place) and whether the added boxes lie on a true
// text line (IoU >= 0.3 with any line of any plate in view).
int CompareAll(uint64_t seed, int limit) {
  cv::setNumThreads(1);
  eval::DoorFrameOptions fo;
  fo.seed = seed;
  fo.max_frames = 348;
  auto gen = eval::DoorFrameGenerator::Create(fo);
  auto now = Make(480, 352, true);
  DbDetectorOptions o;
  o.input_width_px = 480;
  o.input_height_px = 352;
  o.second_look.light_plate.trim_fraction = 0.0f;
  auto before = DbDetector::Create(JoinModelPath(ResolveModelDir(), kPpocrDetModelFile), o);
  if (!gen.ok() || !now.ok() || !before.ok()) return 1;
  int added_true = 0, added_false = 0, removed = 0, changed = 0;
  for (int i = 0; i < std::min<int>(limit, (*gen)->size()); ++i) {
    absl::StatusOr<eval::DoorFrame> f = (*gen)->Render(i);
    if (!f.ok()) return 1;
    auto a = (*before)->Detect(f->bgr);
    auto b = (*now)->Detect(f->bgr);
    if (!a.ok() || !b.ok()) return 1;
    bool same = a->size() == b->size();
    for (size_t k = 0; same && k < a->size(); ++k) {
      same = IoU((*a)[k].quad_px, (*b)[k].quad_px) > 0.99;
    }
    if (same) continue;
    ++changed;
    std::printf("frame %d %s target \"%s\": %zu -> %zu boxes\n", i, f->spec.world.c_str(),
                f->Target().lines.empty() ? "" : f->Target().lines[0].c_str(), a->size(),
                b->size());
    for (const TextRegion& r : *b) {
      bool old = false;
      for (const TextRegion& q : *a) old |= IoU(r.quad_px, q.quad_px) > 0.9;
      if (old) continue;
      double best = 0;
      for (const eval::TextTruth& t : f->texts) {
        for (const auto& lq : t.line_quads) best = std::max(best, IoU(r.quad_px, lq));
      }
      const cv::Rect2f bb = Bounds(r.quad_px);
      std::printf("  new box (%.0f,%.0f) %.0fx%.0f best true-line IoU %.2f\n", bb.x, bb.y,
                  bb.width, bb.height, best);
      (best >= 0.3 ? added_true : added_false)++;
    }
    if (b->size() < a->size()) ++removed;
  }
  std::printf("seed %d: frames with other boxes %d; new boxes on a true line %d, elsewhere %d; "
              "frames with fewer boxes %d\n",
              static_cast<int>(seed), changed, added_true, added_false, removed);
  return 0;
}

int Main(int argc, char** argv) {
  uint64_t seed = 1;
  std::vector<int> frames;
  std::string out = "/tmp/plate_cues";
  std::vector<std::string> images;
  int compare_all = 0;  // frames 0..N-1
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seed") {
      if (!absl::SimpleAtoi(argv[i + 1], &seed)) return 2;
    } else if (a == "--frames") {
      for (absl::string_view s : absl::StrSplit(argv[i + 1], ',')) {
        int f = 0;
        if (!absl::SimpleAtoi(s, &f)) return 2;
        frames.push_back(f);
      }
    } else if (a == "--compare_all") {
      if (!absl::SimpleAtoi(argv[i + 1], &compare_all)) return 2;
    } else if (a == "--images") {
      for (absl::string_view s : absl::StrSplit(argv[i + 1], ',')) images.emplace_back(s);
    } else if (a == "--out") {
      out = argv[i + 1];
    } else {
      std::cerr << "unknown flag " << a << "\n";
      return 2;
    }
  }
  if (!images.empty()) return ProbeImages(images);
  if (compare_all > 0) return CompareAll(seed, compare_all);
  if (frames.empty()) {
    std::cerr << "usage: plate_cue_probe --seed S --frames A,B,... [--out DIR]\n";
    return 2;
  }
  cv::setNumThreads(1);
  eval::DoorFrameOptions fo;
  fo.seed = seed;
  fo.max_frames = 348;
  auto gen = eval::DoorFrameGenerator::Create(fo);
  auto first = Make(480, 352, false);
  auto service = Make(480, 352, true);
  auto window_net = Make(224, 160, false);
  if (!gen.ok() || !first.ok() || !service.ok() || !window_net.ok()) {
    std::cerr << "setup failed\n";
    return 1;
  }
  const DbSecondLookOptions look;
  for (const int index : frames) {
    absl::StatusOr<eval::DoorFrame> f = (*gen)->Render(index);
    if (!f.ok()) {
      std::cerr << f.status() << "\n";
      return 1;
    }
    const eval::TextTruth& t = f->Target();
    const std::array<cv::Point2f, 4>& line = t.line_quads.at(0);
    const cv::Rect2f plate = Bounds(t.plate_quad), lb = Bounds(line);
    std::printf("seed %d frame %d: %s %s standoff %.2f m truth \"%s\"\n", static_cast<int>(seed),
                index, f->spec.world.c_str(), f->spec.door_id.c_str(), f->spec.standoff_m,
                t.lines.at(0).c_str());
    std::printf("  true plate (%.0f,%.0f) %.0fx%.0f, line (%.0f,%.0f) %.0fx%.0f\n", plate.x,
                plate.y, plate.width, plate.height, lb.x, lb.y, lb.width, lb.height);
    cv::Mat overlay = f->bgr.clone();
    auto fp = (*first)->Detect(f->bgr);
    if (fp.ok()) Print("first pass", *fp, line, &overlay, {0, 0, 255});
    for (const double c : look.plate_adaptive_c) {
      DoorplateDetectorOptions o = look.doorplate;
      o.adaptive_c = c;
      auto d = DoorplateDetector::Create(o);
      auto plates = (*d)->Detect(f->bgr);
      if (plates.ok()) {
        Print(absl::StrCat("doorplate c=", c).c_str(), *plates, t.plate_quad, &overlay,
              {255, 0, 0});
        DescribePlates(f->bgr, *plates);
      }
    }
    auto lights = FindLightPlates(f->bgr, look.light_plate);
    if (lights.ok()) Print("light plates (iou vs plate)", *lights, t.plate_quad, &overlay,
                           {0, 255, 255});
    LightPlateOptions any_chroma = look.light_plate;
    any_chroma.max_chroma = 255.0;
    auto all_lights = FindLightPlates(f->bgr, any_chroma);
    if (all_lights.ok()) {
      for (const TextRegion& r : *all_lights) {
        std::printf("    light plate without the chroma check at (%.0f,%.0f): chroma %.1f\n",
                    Bounds(r.quad_px).x, Bounds(r.quad_px).y, QuadChroma(f->bgr, r.quad_px));
      }
    }
    cv::Mat grey;
    cv::cvtColor(f->bgr, grey, cv::COLOR_BGR2GRAY);
    auto ink = PlateInkLines(grey, t.plate_quad, look.plate_ink);
    if (ink.ok()) Print("ink lines of the TRUE plate", *ink, line, nullptr, {});
    const cv::Rect window =
        cv::Rect(cvRound(plate.x - plate.width / 2), cvRound(plate.y - plate.height / 2),
                 cvRound(plate.width * 2), cvRound(plate.height * 2)) &
        cv::Rect(0, 0, f->bgr.cols, f->bgr.rows);
    auto win = (*window_net)->Detect(f->bgr(window));
    if (win.ok()) {
      for (TextRegion& r : *win) {
        for (cv::Point2f& p : r.quad_px) p += cv::Point2f(window.x, window.y);
      }
      Print("DB 224x160 on a 2x window around the true plate", *win, line, nullptr, {});
    }
    {
      // Why the filters miss: contours near the true plate, per step.
      const cv::Rect near = cv::Rect(cvRound(plate.x - 10), cvRound(plate.y - 10),
                                     cvRound(plate.width + 20), cvRound(plate.height + 20)) &
                            cv::Rect(0, 0, f->bgr.cols, f->bgr.rows);
      cv::Mat crop;
      cv::resize(f->bgr(near), crop, cv::Size(), 6, 6, cv::INTER_NEAREST);
      cv::imwrite(absl::StrCat(out, "/plate_s", seed, "_f", index, "_x6.png"), crop);
      ProbeDoorplate(f->bgr, near, look.doorplate, look.plate_adaptive_c, out,
                     absl::StrCat(seed, "_f", index));
      ProbeLight(f->bgr, near, look.light_plate, out, absl::StrCat(seed, "_f", index));
    }
    auto all = (*service)->Detect(f->bgr);
    if (all.ok()) Print("service detector", *all, line, &overlay, {0, 255, 0});
    cv::imwrite(absl::StrCat(out, "/cues_s", seed, "_f", index, ".png"), overlay);
  }
  return 0;
}

}  // namespace
}  // namespace signmap::ocr

int main(int argc, char** argv) { return signmap::ocr::Main(argc, argv); }
