// The classical text detectors and the registry on rendered doorplates
// (ocr_test_util.h: "Room 512" / "Dr. Anna Weber" on a 340x170 px plate with
// a 3 px grey border on a textured wall, rotated, blurred, noisy).
//
// A detector "finds the plate text" when one of its boxes overlaps a true
// line box with IoU at least:
//   morph 0.4, mser / mser_nms 0.5 — line boxes around the glyphs;
//   patch_lr 0.3 — 3 px cells of a 10 px window grid, boxes a few px off
//     and the two lines of the plate may merge into one box.
// The doorplate filter returns the plate itself: every corner within 3 px.
// BoxesPerFrame prints the average boxes per frame on 30 frames.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "libs/ocr/detector_registry.h"
#include "libs/ocr/detector_util.h"
#include "libs/ocr/doorplate_detector.h"
#include "libs/ocr/ocr_test_util.h"

namespace signmap::ocr {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<TextDetector> Make(const std::string& name) {
  absl::StatusOr<std::unique_ptr<TextDetector>> d = CreateDetector(name);
  EXPECT_TRUE(d.ok()) << name << ": " << d.status();
  return d.ok() ? std::move(d).value() : nullptr;
}

double BestIoU(const std::vector<TextRegion>& regions, const testing::RenderedScene& scene) {
  double best = 0;
  for (const TextRegion& r : regions) {
    for (const testing::RenderedLine& line : scene.lines) {
      best = std::max(best, testing::QuadIoU(r.quad_px, line.quad_px));
    }
  }
  return best;
}

// The plate of RenderDoorplateScene (cv::Rect(150, 140, 340, 170), drawn
// with a 3 px border centred on its edges) after the scene's rotation.
std::array<cv::Point2f, 4> TruePlateCorners(double rotation_deg) {
  std::vector<cv::Point2f> pts = {{149, 139}, {490, 139}, {490, 310}, {149, 310}};
  const cv::Mat R = cv::getRotationMatrix2D(cv::Point2f(320, 240), rotation_deg, 1.0);
  cv::transform(pts, pts, R);
  return {pts[0], pts[1], pts[2], pts[3]};
}

// The test plate's border is grey 120 (YCrCb 120, 128, 128); its drop
// shadow, offset by (4, 5) px, is as dark but bluish-brown (Cb ~121). Paper
// 003 sets the colour box from a histogram of the plates' borders (Fig. 9);
// the box here is that border's colour, which also excludes the shadow.
DoorplateDetectorOptions TestPlateOptions() {
  DoorplateDetectorOptions o;
  o.y_min = 95;
  o.y_max = 150;
  o.cr_min = 120;
  o.cr_max = 136;
  o.cb_min = 125;
  o.cb_max = 135;
  o.min_aspect = 1.6;  // 340 x 170 px: 2.0
  o.max_aspect = 2.4;
  o.close_px = 3;  // the synthetic border has no gaps; 5 would bridge into the shadow
  return o;
}

struct Case {
  const char* name;
  double min_iou;
};

class DetectorFindsPlateTest : public ::testing::TestWithParam<Case> {};

TEST_P(DetectorFindsPlateTest, BoxOverlapsTheTruth) {
  std::unique_ptr<TextDetector> detector = Make(GetParam().name);
  ASSERT_NE(detector, nullptr);
  for (double rotation : {-4.0, 0.0, 3.0}) {
    const testing::RenderedScene scene = testing::RenderDoorplateScene(rotation, 3);
    const absl::StatusOr<std::vector<TextRegion>> regions = detector->Detect(scene.bgr);
    ASSERT_TRUE(regions.ok()) << regions.status();
    EXPECT_GE(BestIoU(*regions, scene), GetParam().min_iou)
        << GetParam().name << " rotation " << rotation << ", " << regions->size() << " boxes";
    for (const TextRegion& r : *regions) {
      EXPECT_GE(r.score, 0.0f);
      EXPECT_LE(r.score, 1.0f);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Classical, DetectorFindsPlateTest,
                         ::testing::Values(Case{"morph", 0.4}, Case{"mser", 0.5},
                                           Case{"mser_nms", 0.5}, Case{"patch_lr", 0.3}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(MserDetectorTest, NmsReducesTheBoxCount) {
  std::unique_ptr<TextDetector> plain = Make("mser");
  std::unique_ptr<TextDetector> nms = Make("mser_nms");
  ASSERT_TRUE(plain && nms);
  EXPECT_EQ(nms->name(), "mser_nms");
  size_t plain_boxes = 0, nms_boxes = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const testing::RenderedScene scene = testing::RenderDoorplateScene(2.0 * seed - 6.0, seed);
    plain_boxes += plain->Detect(scene.bgr)->size();
    nms_boxes += nms->Detect(scene.bgr)->size();
  }
  EXPECT_LT(nms_boxes, plain_boxes);
}

// A 15 x 12 cm-shaped plate (aspect 1.25, paper 003) in the simulator's
// colours (background 235, 235, 225; 60, 60, 60 border) seen in perspective
// on a textured wall; the truth is `corners`, where the plate's outer edge
// lands. No shadow.
cv::Mat RenderPerspectivePlate(const std::array<cv::Point2f, 4>& corners, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat wall(480, 640, CV_8UC3);
  rng.fill(wall, cv::RNG::UNIFORM, cv::Scalar(150, 165, 175), cv::Scalar(175, 190, 200));
  cv::GaussianBlur(wall, wall, cv::Size(0, 0), 2.0);
  cv::Mat plate(240, 300, CV_8UC3, cv::Scalar(225, 235, 235));
  cv::rectangle(plate, cv::Rect(0, 0, 300, 240), cv::Scalar(60, 60, 60), 24);  // 12 px inside
  cv::putText(plate, "512", cv::Point(60, 160), cv::FONT_HERSHEY_SIMPLEX, 3.0,
              cv::Scalar(20, 20, 20), 8, cv::LINE_AA);
  const std::vector<cv::Point2f> src = {{0, 0}, {300, 0}, {300, 240}, {0, 240}};
  const cv::Mat H =
      cv::getPerspectiveTransform(src, std::vector<cv::Point2f>(corners.begin(), corners.end()));
  cv::Mat warped, mask;
  cv::warpPerspective(plate, warped, H, wall.size(), cv::INTER_LINEAR);
  cv::warpPerspective(cv::Mat(plate.size(), CV_8U, cv::Scalar(255)), mask, H, wall.size(),
                      cv::INTER_LINEAR);
  cv::Mat alpha;
  mask.convertTo(alpha, CV_32F, 1.0 / 255);
  cv::cvtColor(alpha, alpha, cv::COLOR_GRAY2BGR);
  cv::Mat wall_f, warped_f;
  wall.convertTo(wall_f, CV_32FC3);
  warped.convertTo(warped_f, CV_32FC3);
  cv::Mat out_f = warped_f.mul(alpha) + wall_f.mul(cv::Scalar::all(1.0) - alpha);
  cv::Mat noise(wall.size(), CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::Mat out;
  cv::Mat(out_f + noise).convertTo(out, CV_8UC3);
  cv::GaussianBlur(out, out, cv::Size(3, 3), 0.7);
  return out;
}

TEST(DoorplateDetectorTest, QuadIsWithinAFewPixelsOfThePlateCorners) {
  // Default options: the simulator's dark neutral border, aspect 1.0-2.2.
  absl::StatusOr<std::unique_ptr<DoorplateDetector>> detector = DoorplateDetector::Create();
  ASSERT_TRUE(detector.ok()) << detector.status();
  const std::vector<std::array<cv::Point2f, 4>> views = {
      {{{200, 150}, {400, 150}, {400, 310}, {200, 310}}},  // frontal
      {{{180, 140}, {420, 160}, {415, 330}, {185, 320}}},  // perspective, yaw
      {{{260, 200}, {350, 195}, {352, 268}, {258, 270}}},  // small, far
  };
  for (size_t v = 0; v < views.size(); ++v) {
    const cv::Mat frame = RenderPerspectivePlate(views[v], 10 + v);
    const absl::StatusOr<std::vector<TextRegion>> plates = (*detector)->Detect(frame);
    ASSERT_TRUE(plates.ok()) << plates.status();
    ASSERT_EQ(plates->size(), 1u) << "view " << v;
    for (int k = 0; k < 4; ++k) {
      EXPECT_LE(cv::norm((*plates)[0].quad_px[k] - views[v][k]), 2.0)
          << "view " << v << " corner " << k << ": " << (*plates)[0].quad_px[k] << " vs "
          << views[v][k];
    }
  }
}

// ocr_test_util's plate has a drop shadow, offset by (4, 5) px, as dark as
// its border and of nearly the same colour: the bottom and right edges land
// on the shadow's outer edge, ~3 px out. Within 5 px.
TEST(DoorplateDetectorTest, ShadowedPlateIsFoundWithinFivePixels) {
  absl::StatusOr<std::unique_ptr<DoorplateDetector>> detector =
      DoorplateDetector::Create(TestPlateOptions());
  ASSERT_TRUE(detector.ok()) << detector.status();
  for (double rotation : {-6.0, 0.0, 4.0}) {
    const testing::RenderedScene scene = testing::RenderDoorplateScene(rotation, 5);
    const absl::StatusOr<std::vector<TextRegion>> plates = (*detector)->Detect(scene.bgr);
    ASSERT_TRUE(plates.ok()) << plates.status();
    ASSERT_EQ(plates->size(), 1u) << "rotation " << rotation;
    const std::array<cv::Point2f, 4> truth = TruePlateCorners(rotation);
    for (int k = 0; k < 4; ++k) {
      EXPECT_LE(cv::norm((*plates)[0].quad_px[k] - truth[k]), k == 2 ? 5.0 : 3.0)
          << "rotation " << rotation << " corner " << k << ": " << (*plates)[0].quad_px[k] << " vs "
          << truth[k];
    }
  }
}

TEST(DoorplateDetectorTest, AspectFilterRejectsTheWrongShape) {
  DoorplateDetectorOptions options = TestPlateOptions();
  options.min_aspect = 1.1;  // paper 003's 15 x 12 cm plates: 1.25
  options.max_aspect = 1.4;
  absl::StatusOr<std::unique_ptr<DoorplateDetector>> detector = DoorplateDetector::Create(options);
  ASSERT_TRUE(detector.ok());
  const absl::StatusOr<std::vector<TextRegion>> plates =
      (*detector)->Detect(testing::RenderDoorplateScene(0.0, 5).bgr);
  ASSERT_TRUE(plates.ok());
  EXPECT_TRUE(plates->empty());
}

TEST(DetectorBadInputTest, InvalidArgumentNeverACrash) {
  const cv::Mat float_image(64, 64, CV_32FC3, cv::Scalar::all(0.5));
  const cv::Mat two_channels(64, 64, CV_8UC2, cv::Scalar::all(10));
  const cv::Mat one_pixel(1, 1, CV_8UC3, cv::Scalar::all(10));
  const cv::Mat thin(5, 400, CV_8UC3, cv::Scalar::all(10));
  for (const char* name : {"morph", "mser", "mser_nms", "patch_lr", "doorplate"}) {
    std::unique_ptr<TextDetector> detector = Make(name);
    ASSERT_NE(detector, nullptr);
    for (const cv::Mat& bad : {cv::Mat(), one_pixel, thin, float_image, two_channels}) {
      const absl::StatusOr<std::vector<TextRegion>> r = detector->Detect(bad);
      EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << name;
      EXPECT_THAT(r.status().message(), HasSubstr("image")) << name;
    }
    // Blank and grey frames are fine and have no text.
    const absl::StatusOr<std::vector<TextRegion>> blank =
        detector->Detect(cv::Mat(64, 64, CV_8UC1, cv::Scalar(128)));
    ASSERT_TRUE(blank.ok()) << name << ": " << blank.status();
    EXPECT_TRUE(blank->empty()) << name;
  }
}

// The ink lines inside the test plate (true corners): one quad per text
// line ("Room 512", "Dr. Anna Weber"), each overlapping its true glyph box.
TEST(PlateInkLinesTest, FindsEachLineOfAKnownPlate) {
  for (double rotation : {-6.0, 0.0, 4.0}) {
    const testing::RenderedScene scene = testing::RenderDoorplateScene(rotation, 5);
    cv::Mat grey;
    cv::cvtColor(scene.bgr, grey, cv::COLOR_BGR2GRAY);
    const absl::StatusOr<std::vector<TextRegion>> lines =
        PlateInkLines(grey, TruePlateCorners(rotation));
    ASSERT_TRUE(lines.ok()) << lines.status();
    ASSERT_EQ(lines->size(), scene.lines.size()) << "rotation " << rotation;
    for (size_t k = 0; k < lines->size(); ++k) {
      EXPECT_GE(testing::QuadIoU((*lines)[k].quad_px, scene.lines[k].quad_px), 0.5)
          << "rotation " << rotation << " line " << k;
    }
  }
}

// A plain wall patch (the same quad on a frame without the plate) holds no line.
TEST(PlateInkLinesTest, BlankQuadHasNoLine) {
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(150));
  cv::randn(grey, cv::Scalar(150), cv::Scalar(4));
  const absl::StatusOr<std::vector<TextRegion>> lines = PlateInkLines(grey, TruePlateCorners(0));
  ASSERT_TRUE(lines.ok()) << lines.status();
  EXPECT_TRUE(lines->empty());
  const absl::StatusOr<std::vector<TextRegion>> plates = FindLightPlates(grey);
  ASSERT_TRUE(plates.ok()) << plates.status();
  EXPECT_TRUE(plates->empty());
}

// A far plate (46 x 30 px, "519") under horizontal motion blur (11 px box):
// the blur erases its dark side borders, so the doorplate filter finds no
// quadrilateral, but it stays a light rectangle holding one ink line.
TEST(FindLightPlatesTest, FindsAPlateWhoseSideBordersBlurErased) {
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(128, 128, 132));
  cv::Mat noise(frame.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(3));
  frame += noise;
  const cv::Rect plate(300, 220, 46, 30);
  cv::rectangle(frame, plate, cv::Scalar(60, 60, 60), 2);
  frame(cv::Rect(plate.x + 2, plate.y + 2, plate.width - 4, plate.height - 4))
      .setTo(cv::Scalar(225, 235, 235));
  cv::putText(frame, "519", cv::Point(plate.x + 8, plate.y + 22), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(40, 40, 40), 2, cv::LINE_AA);
  cv::blur(frame, frame, cv::Size(11, 1));
  const absl::StatusOr<std::vector<TextRegion>> doorplates =
      (*DoorplateDetector::Create())->Detect(frame);
  ASSERT_TRUE(doorplates.ok());
  EXPECT_TRUE(doorplates->empty()) << "the doorplate filter finds it: the test is stale";
  const absl::StatusOr<std::vector<TextRegion>> plates = FindLightPlates(frame);
  ASSERT_TRUE(plates.ok()) << plates.status();
  ASSERT_EQ(plates->size(), 1u);
  EXPECT_GE(testing::QuadIoU((*plates)[0].quad_px, RectToQuad(cv::Rect2f(plate))), 0.6);
  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  const absl::StatusOr<std::vector<TextRegion>> lines = PlateInkLines(grey, (*plates)[0].quad_px);
  ASSERT_TRUE(lines.ok()) << lines.status();
  ASSERT_EQ(lines->size(), 1u);
  const cv::Rect2f text(plate.x + 6, plate.y + 10, 36, 14);  // "519" with the blur's spread
  EXPECT_GE(testing::QuadIoU((*lines)[0].quad_px, RectToQuad(text)), 0.4);
}

// A light rectangle holding an ink line, as FindsAPlateWhoseSideBordersBlurErased
// draws it, in the plate colour `plate_bgr` (BGR).
cv::Mat LightPlateFrame(const cv::Scalar& plate_bgr, const cv::Rect& plate) {
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(128, 128, 132));
  cv::Mat noise(frame.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(3));
  frame += noise;
  cv::rectangle(frame, plate, cv::Scalar(60, 60, 60), 2);
  frame(cv::Rect(plate.x + 2, plate.y + 2, plate.width - 4, plate.height - 4)).setTo(plate_bgr);
  cv::putText(frame, "519", cv::Point(plate.x + 8, plate.y + 22), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(40, 40, 40), 2, cv::LINE_AA);
  cv::blur(frame, frame, cv::Size(11, 1));
  return frame;
}

// Plates are white or light grey (the simulator's: BGR 225, 235, 235,
// chroma ~5); a light-blue rectangle of the same brightness and ink (a lamp
// highlight on a real photo is such a blob: chroma ~30) is no plate.
TEST(FindLightPlatesTest, ColouredLightBlobIsNoPlate) {
  const cv::Rect plate(300, 220, 46, 30);
  const cv::Mat white = LightPlateFrame(cv::Scalar(225, 235, 235), plate);
  const cv::Mat blue = LightPlateFrame(cv::Scalar(250, 215, 170), plate);  // Cr ~103, Cb ~153
  const absl::StatusOr<std::vector<TextRegion>> on_white = FindLightPlates(white);
  ASSERT_TRUE(on_white.ok()) << on_white.status();
  EXPECT_EQ(on_white->size(), 1u);
  LightPlateOptions any_colour;
  any_colour.max_chroma = 255.0;
  const absl::StatusOr<std::vector<TextRegion>> blue_any = FindLightPlates(blue, any_colour);
  ASSERT_TRUE(blue_any.ok()) << blue_any.status();
  EXPECT_EQ(blue_any->size(), 1u) << "the blue blob is no light plate at all: the test is stale";
  const absl::StatusOr<std::vector<TextRegion>> on_blue = FindLightPlates(blue);
  ASSERT_TRUE(on_blue.ok()) << on_blue.status();
  EXPECT_TRUE(on_blue->empty());
  // A grey frame has no chroma: the check does not apply.
  cv::Mat grey;
  cv::cvtColor(blue, grey, cv::COLOR_BGR2GRAY);
  const absl::StatusOr<std::vector<TextRegion>> on_grey = FindLightPlates(grey);
  ASSERT_TRUE(on_grey.ok()) << on_grey.status();
  EXPECT_EQ(on_grey->size(), 1u);
}

// Wall specks just above and below a plate: the vertical bridge grows them
// into thin spurs on the plate's blob (no longer a rectangle); the
// horizontal opening removes them and the plate is found.
TEST(FindLightPlatesTest, SpecksAboveAndBelowDoNotHideThePlate) {
  const cv::Rect plate(300, 220, 46, 30);
  cv::Mat frame = LightPlateFrame(cv::Scalar(225, 235, 235), plate);
  // Light specks 3 x 4 px, 6-8 px above and below the plate, left and right.
  for (const int x : {308, 334}) {
    frame(cv::Rect(x, plate.y - 10, 3, 4)).setTo(cv::Scalar(175, 180, 180));
    frame(cv::Rect(x + 4, plate.y + plate.height + 6, 3, 4)).setTo(cv::Scalar(175, 180, 180));
  }
  LightPlateOptions no_opening;
  no_opening.spur_px = 1;
  no_opening.trim_fraction = 0.0f;  // the protrusion trim also cuts these spurs off
  const absl::StatusOr<std::vector<TextRegion>> before = FindLightPlates(frame, no_opening);
  ASSERT_TRUE(before.ok()) << before.status();
  EXPECT_TRUE(before->empty()) << "found without the opening: the test is stale";
  const absl::StatusOr<std::vector<TextRegion>> plates = FindLightPlates(frame);
  ASSERT_TRUE(plates.ok()) << plates.status();
  ASSERT_EQ(plates->size(), 1u);
  EXPECT_GE(testing::QuadIoU((*plates)[0].quad_px, RectToQuad(cv::Rect2f(plate))), 0.6);
}

// Light wall reaching through gaps in a blurred plate's bottom border grows
// legs under the plate's blob (seed 5 f332: 8 px wide legs under a 50 px
// plate, rectangularity 0.65): too wide for the spur opening, they are cut
// off as rows holding less than half of the widest row, and the plate is
// found.
TEST(FindLightPlatesTest, LightLegsBelowThePlateAreTrimmed) {
  const cv::Rect plate(300, 220, 46, 30);
  cv::Mat frame = LightPlateFrame(cv::Scalar(225, 235, 235), plate);
  for (const int x : {308, 330}) {
    frame(cv::Rect(x, plate.y + plate.height - 2, 8, 16)).setTo(cv::Scalar(215, 222, 222));
  }
  LightPlateOptions no_trim;
  no_trim.trim_fraction = 0.0f;
  const absl::StatusOr<std::vector<TextRegion>> before = FindLightPlates(frame, no_trim);
  ASSERT_TRUE(before.ok()) << before.status();
  EXPECT_TRUE(before->empty()) << "found without the trim: the test is stale";
  const absl::StatusOr<std::vector<TextRegion>> plates = FindLightPlates(frame);
  ASSERT_TRUE(plates.ok()) << plates.status();
  ASSERT_EQ(plates->size(), 1u);
  EXPECT_GE(testing::QuadIoU((*plates)[0].quad_px, RectToQuad(cv::Rect2f(plate))), 0.6);
  LightPlateOptions bad;
  bad.trim_fraction = 1.0f;
  const absl::Status s = FindLightPlates(frame, bad).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("trim_fraction"));
}

TEST(PlateInkLinesTest, BadInputIsInvalidArgument) {
  const cv::Mat grey(64, 64, CV_8UC1, cv::Scalar(128));
  const std::array<cv::Point2f, 4> quad = {{{4, 4}, {60, 4}, {60, 40}, {4, 40}}};
  EXPECT_EQ(PlateInkLines(cv::Mat(), quad).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(PlateInkLines(cv::Mat(64, 64, CV_8UC3), quad).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::array<cv::Point2f, 4> nan_quad = quad;
  nan_quad[2].x = std::nanf("");
  EXPECT_EQ(PlateInkLines(grey, nan_quad).status().code(), absl::StatusCode::kInvalidArgument);
  PlateInkOptions bad;
  bad.row_ink_fraction = 0.0f;
  const absl::Status s = PlateInkLines(grey, quad, bad).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("row_ink_fraction"));
  LightPlateOptions bad_light;
  bad_light.background_block_px = 40;
  const absl::Status sl = FindLightPlates(grey, bad_light).status();
  EXPECT_EQ(sl.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(sl.message(), HasSubstr("background_block_px"));
  LightPlateOptions bad_chroma;
  bad_chroma.max_chroma = -1.0;
  EXPECT_THAT(FindLightPlates(grey, bad_chroma).status().message(), HasSubstr("max_chroma"));
  LightPlateOptions bad_spur;
  bad_spur.spur_px = 0;
  EXPECT_THAT(FindLightPlates(grey, bad_spur).status().message(), HasSubstr("spur_px"));
  EXPECT_EQ(FindLightPlates(cv::Mat(8, 8, CV_8UC3)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(DetectorRegistryTest, NamesAndErrors) {
  EXPECT_THAT(DetectorNames(),
              ::testing::ElementsAre("morph", "mser", "mser_nms", "patch_lr", "doorplate", "db"));
  for (const std::string& name : DetectorNames()) {
    if (name == "db") continue;
    std::unique_ptr<TextDetector> d = Make(name);
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->name(), name);
  }
  const absl::StatusOr<std::unique_ptr<TextDetector>> unknown = CreateDetector("swt");
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(unknown.status().message(), HasSubstr("detector"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("mser_nms"));
  DetectorRegistryOptions options;
  options.model_dir = "/nonexistent/models";
  EXPECT_EQ(CreateDetector("db", options).status().code(), absl::StatusCode::kNotFound);
  options.patch_lr_weights_path = "/nonexistent/patch_lr_v1.txt";
  EXPECT_EQ(CreateDetector("patch_lr", options).status().code(), absl::StatusCode::kNotFound);
  options.mser.delta = 0;
  EXPECT_THAT(CreateDetector("mser", options).status().message(), HasSubstr("mser.delta"));
}

// Average boxes per frame on 30 rendered frames (rotation -7..+7°, 30 noise
// seeds), printed for the report; also the fraction of frames where the
// plate text was found (IoU >= 0.3 with a line; doorplate: IoU >= 0.8 with
// the plate). Paper 000 Table 1: morph 7.4, MSER 9.2, MSER+NMS 6.9.
TEST(DetectorBenchTest, BoxesPerFrame) {
  constexpr int kFrames = 30;
  std::vector<testing::RenderedScene> scenes;
  for (int i = 0; i < kFrames; ++i) {
    scenes.push_back(testing::RenderDoorplateScene(-7.0 + 14.0 * i / (kFrames - 1), 100 + i));
  }
  std::printf("detector   boxes/frame  found(IoU>=0.3)\n");
  for (const char* name : {"morph", "mser", "mser_nms", "patch_lr", "doorplate"}) {
    DetectorRegistryOptions options;
    options.doorplate = TestPlateOptions();
    absl::StatusOr<std::unique_ptr<TextDetector>> detector = CreateDetector(name, options);
    ASSERT_TRUE(detector.ok());
    size_t boxes = 0;
    int found = 0;
    const int64_t start = cv::getTickCount();
    for (int i = 0; i < kFrames; ++i) {
      const absl::StatusOr<std::vector<TextRegion>> r = (*detector)->Detect(scenes[i].bgr);
      ASSERT_TRUE(r.ok());
      boxes += r->size();
      if (std::string(name) == "doorplate") {  // plates, not lines: IoU with the plate
        const std::array<cv::Point2f, 4> plate = TruePlateCorners(-7.0 + 14.0 * i / (kFrames - 1));
        bool hit = false;
        for (const TextRegion& region : *r) hit |= testing::QuadIoU(region.quad_px, plate) >= 0.8;
        found += hit;
      } else {
        found += BestIoU(*r, scenes[i]) >= 0.3;
      }
    }
    const double ms = (cv::getTickCount() - start) * 1000.0 / cv::getTickFrequency() / kFrames;
    std::printf("%-10s %11.2f  %6d/%d   %.1f ms/frame\n", name,
                static_cast<double>(boxes) / kFrames, found, kFrames, ms);
  }
}

}  // namespace
}  // namespace signmap::ocr
