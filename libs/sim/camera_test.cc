// Tests of the simulated camera against analytic geometry: plate boxes,
// vanishing point, depth, pose math, distortion, determinism, and (when the
// tesseract CLI is installed) legibility of a plate.
#include "libs/sim/camera.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace signmap::sim {
namespace {

constexpr double kWallHeight = 2.6;
constexpr double kHalfWidth = 0.925;

// A 10 m x 1.85 m corridor along +x (x in [0, 10], y in [-0.925, 0.925]),
// doors 512 (north wall, x = 3) and 513 (south wall, x = 6); plates at the
// default offset 0.75 m along the wall tangent.
World TestCorridor() {
  World w;
  w.name = "test-corridor";
  w.wall_height_m = kWallHeight;
  w.texture_seed = 7;
  w.spaces.push_back({"c", SpaceKind::kCorridor, Rect{0, -kHalfWidth, 10, kHalfWidth}});
  Door north;
  north.id = "d512";
  north.center = {3.0, kHalfWidth};
  north.normal = {0, -1};
  north.plate = Plate{};
  north.plate->lines = {"512"};
  Door south;
  south.id = "d513";
  south.center = {6.0, -kHalfWidth};
  south.normal = {0, 1};
  south.color = {90, 110, 140};
  south.plate = Plate{};
  south.plate->lines = {"513"};
  w.doors = {north, south};
  return w;
}

// The centre of door d's plate in map.
Eigen::Vector3d PlateCentre(const Door& d) {
  const Eigen::Vector2d t(-d.normal.y(), d.normal.x());
  const Eigen::Vector2d c = d.center + d.plate->offset_m * t;
  return {c.x(), c.y(), d.plate->center_height_m};
}

std::unique_ptr<CameraRenderer> MakeRenderer(const World& world, CameraOptions options) {
  absl::StatusOr<std::unique_ptr<CameraRenderer>> r = CameraRenderer::Create(world, options);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *std::move(r) : nullptr;
}

CameraOptions Clean() {
  CameraOptions o;
  o.difficulty = Difficulty::kClean;
  return o;
}

// A robot pose whose camera (mount x 0.1, height 1.2) stands `dist` in front of
// door d's plate, looking straight at it, with the optical centre at plate height.
std::pair<Pose2D, CameraMount> FacingPlate(const Door& d, double dist) {
  const Eigen::Vector3d p = PlateCentre(d);
  const Eigen::Vector2d cam = Eigen::Vector2d(p.x(), p.y()) + dist * d.normal;
  const double yaw = std::atan2(-d.normal.y(), -d.normal.x());
  CameraMount m;
  m.x_m = 0.0;
  m.height_m = p.z();
  return {Pose2D{cam.x(), cam.y(), yaw}, m};
}

TEST(CameraPoseTest, OpticalAxisFollowsPanAndTilt) {
  const Pose2D base{1.0, 2.0, M_PI / 2};  // robot facing +y
  CameraMount m;
  m.x_m = 0.2, m.y_m = 0.0, m.height_m = 1.0;
  Eigen::Isometry3d T = CameraRenderer::CameraPose(base, m);
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1.0, 2.2, 1.0), 1e-12));
  EXPECT_TRUE(T.linear().col(2).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));   // z forward = +y
  EXPECT_TRUE(T.linear().col(0).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));   // x right = +x
  EXPECT_TRUE(T.linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));  // y down

  m.pan_rad = M_PI / 2;  // pan left: now looking along -x
  T = CameraRenderer::CameraPose(base, m);
  EXPECT_TRUE(T.linear().col(2).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  EXPECT_TRUE(
      T.translation().isApprox(Eigen::Vector3d(1.0, 2.2, 1.0), 1e-12));  // pans about the mount

  m.pan_rad = 0.0;
  m.tilt_rad = 0.3;  // look up
  T = CameraRenderer::CameraPose(base, m);
  EXPECT_TRUE(T.linear().col(2).isApprox(Eigen::Vector3d(0, std::cos(0.3), std::sin(0.3)), 1e-12));
  EXPECT_NEAR(T.linear().col(0).z(), 0.0, 1e-12);  // tilt keeps the horizon level
  EXPECT_TRUE(T.linear().isUnitary(1e-12));
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
}

TEST(CameraPoseTest, PanTowardNearestPlate) {
  const World w = TestCorridor();
  const Pose2D base{3.5, 0.0, 0.0};
  CameraMount m;
  const FacingDoor f = PanTowardNearestPlate(w, base, m);
  ASSERT_EQ(f.door_index, 0);
  m.pan_rad = f.pan_rad;
  const Eigen::Isometry3d T = CameraRenderer::CameraPose(base, m);
  const Eigen::Vector3d to_plate = PlateCentre(w.doors[0]) - T.translation();
  const Eigen::Vector3d axis = T.linear().col(2);
  // Horizontal direction matches.
  EXPECT_NEAR(std::atan2(axis.y(), axis.x()), std::atan2(to_plate.y(), to_plate.x()), 1e-9);
}

TEST(CameraOptionsTest, ValidateNamesTheField) {
  CameraOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.intrinsics.fx = 0;
  const absl::Status st = o.Validate();
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("intrinsics.fx"), std::string::npos) << st;
  EXPECT_FALSE(CameraRenderer::Create(TestCorridor(), o).ok());
}

TEST(CameraRendererTest, MissingFontIsNotFound) {
  World w = TestCorridor();
  w.doors[0].plate->style.font = "NoSuchFont-Regular";
  const auto r = CameraRenderer::Create(w, Clean());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound) << r.status();
}

// Analytic pinhole projection of a map point with K (no distortion).
Eigen::Vector2d Project(const Eigen::Isometry3d& T_map_camera, const CameraIntrinsics& k,
                        const Eigen::Vector3d& p_map) {
  const Eigen::Vector3d p = T_map_camera.inverse() * p_map;
  return {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
}

// The four plate corners (TL, TR, BR, BL as seen from the corridor), 2 mm off the wall.
std::vector<Eigen::Vector3d> PlateCorners(const Door& d) {
  const Eigen::Vector3d c = PlateCentre(d) + 0.002 * Eigen::Vector3d(d.normal.x(), d.normal.y(), 0);
  const Eigen::Vector3d t(-d.normal.y(), d.normal.x(), 0), up(0, 0, 1);
  const double hw = 0.5 * d.plate->width_m, hh = 0.5 * d.plate->height_m;
  return {c - hw * t + hh * up, c + hw * t + hh * up, c + hw * t - hh * up, c - hw * t - hh * up};
}

// A corridor whose plate 512 is saturated blue, so its pixels are unmistakable.
World BluePlateCorridor() {
  World w = TestCorridor();
  w.doors[0].plate->style.background = {30, 60, 220};
  w.doors[0].plate->style.border = {30, 60, 220};
  w.doors[0].plate->style.text_color = {30, 60, 220};
  return w;
}
bool IsBlue(const cv::Vec3b& p) { return p[0] > 150 && p[1] < 110 && p[2] < 80; }

void ExpectPlateInBox(const CameraRenderer& r, const World& w, const Pose2D& base,
                      const CameraMount& m, double min_fraction_inside) {
  const RenderedView v = r.Render(base, m, 0);
  const CameraIntrinsics k;
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  for (const Eigen::Vector3d& c : PlateCorners(w.doors[0])) {
    const Eigen::Vector2d px = Project(v.T_map_camera, k, c);
    u0 = std::min(u0, px.x()), u1 = std::max(u1, px.x()), v0 = std::min(v0, px.y()),
    v1 = std::max(v1, px.y());
  }
  ASSERT_GT(u1 - u0, 10.0);
  int inside = 0, inside_blue = 0, outside_blue = 0;
  for (int y = 0; y < v.bgr.rows; ++y) {
    for (int x = 0; x < v.bgr.cols; ++x) {
      const bool in = x >= u0 - 0.5 && x <= u1 + 0.5 && y >= v0 - 0.5 && y <= v1 + 0.5;
      const bool near = x >= u0 - 1.5 && x <= u1 + 1.5 && y >= v0 - 1.5 && y <= v1 + 1.5;
      const bool blue = IsBlue(v.bgr.at<cv::Vec3b>(y, x));
      if (in) ++inside, inside_blue += blue;
      if (!near && blue) ++outside_blue;
    }
  }
  EXPECT_EQ(outside_blue, 0) << "plate pixels outside the predicted box";
  EXPECT_GE(inside_blue, min_fraction_inside * inside) << inside_blue << " of " << inside;
  // Ground truth corners are the analytic ones.
  ASSERT_EQ(v.texts.size() >= 1, true);
  const VisibleText* t = nullptr;
  for (const VisibleText& x : v.texts) {
    if (x.source == VisibleText::Source::kPlate && x.index == 0) t = &x;
  }
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->corners_px.size(), 4u);
  const std::vector<Eigen::Vector3d> corners = PlateCorners(w.doors[0]);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d px = Project(v.T_map_camera, k, corners[i]);
    EXPECT_NEAR(t->corners_px[i].x, px.x(), 1e-3);
    EXPECT_NEAR(t->corners_px[i].y, px.y(), 1e-3);
  }
  EXPECT_EQ(t->lines, std::vector<std::string>{"512"});
  EXPECT_NEAR(t->distance_m, (PlateCentre(w.doors[0]) - v.T_map_camera.translation()).norm(), 0.01);
  EXPECT_GT(t->visible_fraction, 0.85);
  EXPECT_LE(t->visible_fraction, 1.0);
}

TEST(CameraRendererTest, PlateLandsInPredictedBoxFacing) {
  const World w = BluePlateCorridor();
  auto r = MakeRenderer(w, Clean());
  ASSERT_NE(r, nullptr);
  const auto [base, m] = FacingPlate(w.doors[0], 1.0);
  ExpectPlateInBox(*r, w, base, m, 0.97);
}

TEST(CameraRendererTest, PlateLandsInPredictedBoxOblique) {
  const World w = BluePlateCorridor();
  auto r = MakeRenderer(w, Clean());
  ASSERT_NE(r, nullptr);
  // From the midline 1.8 m before the plate, panned and tilted toward it.
  const Pose2D base{2.0, -0.2, 0.1};
  CameraMount m;
  m.pan_rad = PanTowardNearestPlate(w, base, m).pan_rad + 0.15;
  m.tilt_rad = 0.2;
  // An oblique plate is a trapezoid in its bounding box: about 3/4 of it.
  ExpectPlateInBox(*r, w, base, m, 0.6);
}

TEST(CameraRendererTest, VanishingPointAtPrincipalPointOnTheMidline) {
  const World w = TestCorridor();
  CameraOptions o = Clean();
  o.render_depth = true;
  auto r = MakeRenderer(w, o);
  ASSERT_NE(r, nullptr);
  CameraMount m;
  m.x_m = 0.0;
  m.height_m = 0.5 * kWallHeight;  // halfway up: floor and ceiling mirror each other
  const Pose2D base{1.0, 0.0, 0.0};
  const RenderedView v = r->Render(base, m, 0);
  ASSERT_EQ(v.depth_m.type(), CV_32F);
  // The end wall x = 10 at depth 9 is a rectangle centred on the principal point.
  const float end = 9.0f;
  int u0 = 1 << 20, u1 = -1, v0 = 1 << 20, v1 = -1;
  for (int y = 0; y < v.depth_m.rows; ++y) {
    for (int x = 0; x < v.depth_m.cols; ++x) {
      if (std::abs(v.depth_m.at<float>(y, x) - end) < 1e-3f) {
        u0 = std::min(u0, x), u1 = std::max(u1, x), v0 = std::min(v0, y), v1 = std::max(v1, y);
      }
    }
  }
  const CameraIntrinsics k;
  ASSERT_GT(u1, u0);
  EXPECT_NEAR(0.5 * (u0 + u1), k.cx, 0.51);
  EXPECT_NEAR(0.5 * (v0 + v1), k.cy, 0.51);
  // Its size is the analytic projection of 1.85 m x 2.6 m at 9 m.
  EXPECT_NEAR(u1 - u0 + 1, k.fx * 2 * kHalfWidth / 9.0, 1.5);
  EXPECT_NEAR(v1 - v0 + 1, k.fy * kWallHeight / 9.0, 1.5);
  // Floor and ceiling boundaries mirror about the horizon through cy: the
  // depth image of the central band is symmetric top to bottom.
  int asym = 0, n = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 280; x < 360; ++x) {
      const float a = v.depth_m.at<float>(y, x), b = v.depth_m.at<float>(479 - y, x);
      ++n;
      if (std::abs(a - b) > 1e-3f * std::max(a, b)) ++asym;
    }
  }
  EXPECT_LT(asym, n / 200) << asym << " of " << n;
  // Left and right wall boundaries: on the horizon row the walls reach the end
  // wall at the same distance from cx.
  EXPECT_NEAR(k.cx - u0, u1 - k.cx, 1.01);
}

TEST(CameraRendererTest, DepthOfWallStraightAheadIsAnalytic) {
  const World w = TestCorridor();
  CameraOptions o = Clean();
  o.render_depth = true;
  auto r = MakeRenderer(w, o);
  ASSERT_NE(r, nullptr);
  CameraMount m;  // x 0.1 forward of base
  const RenderedView ahead = r->Render(Pose2D{2.0, 0.3, 0.0}, m, 0);
  ASSERT_FALSE(ahead.depth_m.empty());
  EXPECT_NEAR(ahead.depth_m.at<float>(240, 320), 10.0 - 2.1, 1e-3);
  // Facing the south wall (y = -0.925) from y = 0.2, between the doors.
  const RenderedView side = r->Render(Pose2D{4.5, 0.3, -M_PI / 2}, m, 0);
  EXPECT_NEAR(side.depth_m.at<float>(240, 320), 0.3 - 0.1 + kHalfWidth, 1e-3);
  // Optical depth, not range: the pixel 200 px right of centre has the same z.
  EXPECT_NEAR(side.depth_m.at<float>(240, 520), 0.3 - 0.1 + kHalfWidth, 1e-3);
}

TEST(CameraRendererTest, DeterministicPerSeedAndFrame) {
  const World w = TestCorridor();
  CameraOptions o;
  o.difficulty = Difficulty::kHard;
  o.seed = 42;
  auto r1 = MakeRenderer(w, o);
  auto r2 = MakeRenderer(w, o);
  ASSERT_NE(r1, nullptr);
  ASSERT_NE(r2, nullptr);
  const Pose2D base{1.0, 0.0, 0.0};
  const CameraMount m;
  const cv::Mat a = r1->Render(base, m, 5).bgr, b = r2->Render(base, m, 5).bgr;
  const cv::Mat c = r1->Render(base, m, 6).bgr;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1) / a.total(), 1.0);
  o.seed = 43;
  auto r3 = MakeRenderer(w, o);
  EXPECT_GT(cv::norm(a, r3->Render(base, m, 5).bgr, cv::NORM_L1) / a.total(), 1.0);
}

TEST(CameraRendererTest, DistortionMapsPointsAsProjectPoints) {
  const World w = BluePlateCorridor();
  CameraOptions o = Clean();
  o.intrinsics.k1 = -0.28, o.intrinsics.k2 = 0.09, o.intrinsics.p1 = 0.0012,
  o.intrinsics.p2 = -0.0008;
  o.intrinsics.k3 = -0.01;
  auto r = MakeRenderer(w, o);
  ASSERT_NE(r, nullptr);
  // Plate well off-centre (upper left) where the distortion is strong.
  auto [base, m] = FacingPlate(w.doors[0], 0.9);
  m.pan_rad = -0.45;
  m.tilt_rad = -0.3;
  const RenderedView v = r->Render(base, m, 0);
  const CameraIntrinsics& k = o.intrinsics;
  const Eigen::Isometry3d T_cm = v.T_map_camera.inverse();
  std::vector<cv::Point3d> pts;
  for (const Eigen::Vector3d& c : PlateCorners(w.doors[0])) {
    const Eigen::Vector3d p = T_cm * c;
    pts.emplace_back(p.x(), p.y(), p.z());
  }
  const Eigen::Vector3d centre = T_cm * (PlateCentre(w.doors[0]) + Eigen::Vector3d(0, -0.002, 0));
  pts.emplace_back(centre.x(), centre.y(), centre.z());
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> D = {k.k1, k.k2, k.p1, k.p2, k.k3};
  std::vector<cv::Point2d> expected;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, expected);
  const VisibleText* t = nullptr;
  for (const VisibleText& x : v.texts) {
    if (x.index == 0 && x.source == VisibleText::Source::kPlate) t = &x;
  }
  ASSERT_NE(t, nullptr);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(t->corners_px[i].x, expected[i].x, 1e-2);
    EXPECT_NEAR(t->corners_px[i].y, expected[i].y, 1e-2);
  }
  // The image agrees: the blue pixels' centroid is the distorted plate centre
  // (the plate is small, so its centroid is near the projected centre).
  double sx = 0, sy = 0;
  int n = 0;
  for (int y = 0; y < v.bgr.rows; ++y) {
    for (int x = 0; x < v.bgr.cols; ++x) {
      if (IsBlue(v.bgr.at<cv::Vec3b>(y, x))) sx += x, sy += y, ++n;
    }
  }
  ASSERT_GT(n, 100);
  const Eigen::Vector2d undistorted(k.fx * centre.x() / centre.z() + k.cx,
                                    k.fy * centre.y() / centre.z() + k.cy);
  ASSERT_GT((undistorted - Eigen::Vector2d(expected[4].x, expected[4].y)).norm(), 15.0)
      << "distortion too weak for a meaningful test";
  EXPECT_NEAR(sx / n, expected[4].x, 1.5);
  EXPECT_NEAR(sy / n, expected[4].y, 1.5);
}

TEST(CameraRendererTest, VisibleFractionOfAPlateHalfOutOfTheImage) {
  const World w = BluePlateCorridor();
  auto r = MakeRenderer(w, Clean());
  ASSERT_NE(r, nullptr);
  auto [base, m] = FacingPlate(w.doors[0], 1.0);
  // Turn so that the plate centre lands on the right image border (u = 639.5).
  m.pan_rad = std::atan(320.0 / 525.0);
  const RenderedView v = r->Render(base, m, 0);
  ASSERT_FALSE(v.texts.empty());
  EXPECT_NEAR(v.texts[0].visible_fraction, 0.5, 0.08);
  // Facing away: nothing.
  m.pan_rad = M_PI;
  EXPECT_TRUE(r->Render(base, m, 0).texts.empty());
}

TEST(CameraRendererTest, TesseractReadsThePlate) {
  if (!std::filesystem::exists("/usr/bin/tesseract")) GTEST_SKIP() << "tesseract CLI not installed";
  const World w = TestCorridor();
  for (Difficulty d : {Difficulty::kClean, Difficulty::kEasy}) {
    CameraOptions o;
    o.difficulty = d;
    auto r = MakeRenderer(w, o);
    ASSERT_NE(r, nullptr);
    const auto [base, m] = FacingPlate(w.doors[0], 1.0);
    const RenderedView v = r->Render(base, m, 1);
    ASSERT_FALSE(v.texts.empty());
    // The text area inside the plate's border (what a text detector returns),
    // padded by half its height with the plate colour: Tesseract reads a
    // tight border as brackets ("[522]"), with FreeType text as much as here.
    const cv::Rect box = cv::boundingRect(v.texts[0].corners_px);
    const int mx = box.width / 10 + 1, my = box.height / 10 + 1;
    const cv::Mat inner =
        v.bgr(cv::Rect(box.x + mx, box.y + my, box.width - 2 * mx, box.height - 2 * my)).clone();
    const int pad = inner.rows / 2;
    cv::Mat crop;  // copyMakeBorder of a clone: of a ROI it would extend into the frame
    cv::copyMakeBorder(inner, crop, pad, pad, pad, pad, cv::BORDER_CONSTANT,
                       cv::mean(inner.row(0)));
    const std::string dir = ::testing::TempDir();
    const std::string png = dir + "/plate_512_" + std::to_string(static_cast<int>(d)) + ".png";
    const std::string txt = png + ".txt";
    ASSERT_TRUE(cv::imwrite(png, crop));
    const std::string cmd =
        "OMP_THREAD_LIMIT=1 tesseract " + png + " - --psm 7 > " + txt + " 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream in(txt);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    EXPECT_EQ(text, "512") << "difficulty " << static_cast<int>(d) << ", crop " << png;
  }
}

// ORB keypoints in a frame (FAST threshold as given: OpenCV's default is 20,
// ORB-SLAM falls back to 7 in weak cells), and how many of the 8 x 6 image
// cells hold at least 3.
std::pair<int, int> OrbCoverage(const cv::Mat& bgr, int fast_threshold) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> kps;
  cv::ORB::create(1000, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, fast_threshold)
      ->detect(grey, kps);
  std::vector<int> cells(48, 0);
  for (const cv::KeyPoint& k : kps) {
    ++cells[std::min(5, static_cast<int>(k.pt.y / 80)) * 8 +
            std::min(7, static_cast<int>(k.pt.x / 80))];
  }
  int covered = 0;
  for (int c : cells) covered += c >= 3;
  return {static_cast<int>(kps.size()), covered};
}

// ORB-SLAM needs corners spread over the image; walls get texture for that.
TEST(CameraRendererTest, OrbFindsFeaturesOnWalls) {
  const World w = TestCorridor();
  CameraOptions o;
  o.difficulty = Difficulty::kEasy;
  auto r = MakeRenderer(w, o);
  ASSERT_NE(r, nullptr);
  struct View {
    Pose2D base;
    double pan_rad;
    int fast_threshold, min_keypoints, min_cells;
  };
  // Down the corridor (at OpenCV's default FAST threshold), and panned 55-70
  // degrees toward a wall as at door areas (paper 000 turns the camera toward
  // the plates; close painted walls are weak, so ORB-SLAM's fallback of 7).
  const View views[] = {{{0.5, 0.0, 0.0}, 0.0, 20, 400, 20}, {{4.0, 0.2, 0.0}, 0.0, 20, 400, 20},
                        {{5.0, 0.0, 0.0}, 1.0, 7, 150, 10},  {{7.0, 0.0, 0.0}, -1.0, 7, 150, 10},
                        {{2.0, -0.3, 0.0}, 1.2, 7, 150, 10}, {{8.5, 0.3, 0.0}, -1.2, 7, 150, 10}};
  CameraMount m;
  int frame = 0;
  for (const View& v : views) {
    m.pan_rad = v.pan_rad;
    const cv::Mat img = r->Render(v.base, m, frame++).bgr;
    const auto [n20, cells20] = OrbCoverage(img, 20);
    const auto [n7, cells7] = OrbCoverage(img, 7);
    std::printf("ORB at x %.1f pan %+.1f: %d keypoints / %d cells (FAST 20), %d / %d (FAST 7)\n",
                v.base.x_m, v.pan_rad, n20, cells20, n7, cells7);
    const int n = v.fast_threshold == 20 ? n20 : n7,
              cells = v.fast_threshold == 20 ? cells20 : cells7;
    EXPECT_GE(n, v.min_keypoints) << "x " << v.base.x_m << " pan " << v.pan_rad;
    EXPECT_GE(cells, v.min_cells) << "x " << v.base.x_m << " pan " << v.pan_rad;
  }
}

// Writes a demo frame when SIGNMAP_CAMERA_DEMO_PNG names a file.
TEST(CameraRendererTest, DemoFrame) {
  const char* path = std::getenv("SIGNMAP_CAMERA_DEMO_PNG");
  if (path == nullptr) GTEST_SKIP() << "set SIGNMAP_CAMERA_DEMO_PNG to write a demo frame";
  const World w = TestCorridor();
  CameraOptions o;
  const char* diff = std::getenv("SIGNMAP_CAMERA_DEMO_DIFFICULTY");
  o.difficulty = diff ? static_cast<Difficulty>(std::atoi(diff)) : Difficulty::kEasy;
  auto r = MakeRenderer(w, o);
  ASSERT_NE(r, nullptr);
  // Robot on the south half of the corridor, 1.3 m from door 512's plate,
  // camera panned so door and plate are in view, as at a door area.
  const Pose2D base{3.6, -0.45, 0.0};
  CameraMount m;
  m.height_m = 1.3;
  m.pan_rad = PanTowardNearestPlate(w, base, m).pan_rad + 0.3;
  m.tilt_rad = 0.05;
  RenderedView v = r->Render(base, m, 3);
  ASSERT_TRUE(cv::imwrite(path, v.bgr));
  const RenderedView down = r->Render(Pose2D{0.5, 0.0, 0.0}, CameraMount{}, 4);
  ASSERT_TRUE(cv::imwrite(std::string(path) + ".corridor.png", down.bgr));
}

}  // namespace
}  // namespace signmap::sim
