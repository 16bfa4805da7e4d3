// CameraRenderer: poses, distortion, ground truth and the degradation chain
// around the ray caster (camera_raster.cc). Distortion is applied by a remap
// precomputed at construction, so the per-frame cost of a distorted camera is
// one cv::remap.
#include "libs/sim/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "libs/sim/camera_effects.h"
#include "libs/sim/camera_raster.h"
#include "libs/sim/camera_scene.h"

namespace signmap::sim {
namespace {

absl::Status FieldError(const char* field, const std::string& rule, double got) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", rule, " (got ", got, ")"));
}

// plumb_bob, exactly as cv::projectPoints.
cv::Point2f ProjectDistorted(const CameraIntrinsics& k, const Eigen::Vector3d& p_cam) {
  const double x = p_cam.x() / p_cam.z(), y = p_cam.y() / p_cam.z();
  const double r2 = x * x + y * y;
  const double radial = 1 + k.k1 * r2 + k.k2 * r2 * r2 + k.k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y;
  return cv::Point2f(static_cast<float>(k.fx * xd + k.cx), static_cast<float>(k.fy * yd + k.cy));
}

class CameraRendererImpl : public CameraRenderer {
 public:
  CameraRendererImpl(const World& world, const CameraOptions& options, Scene scene)
      : world_(world),
        options_(options),
        scene_(std::move(scene)),
        params_(DegradationFor(options.difficulty)) {
    const CameraIntrinsics& k = options_.intrinsics;
    canvas_ = {k.width_px, k.height_px, k.fx, k.fy, k.cx, k.cy};
    if (k.HasDistortion()) SetUpDistortion();
    vignette_ = MakeVignette(cv::Size(k.width_px, k.height_px), k.cx, k.cy, params_.vignette);
    noise_table_ = MakeNoiseTable(params_.noise_sigma);
  }

  RenderedView Render(const Pose2D& T_map_base, const CameraMount& mount,
                      uint64_t frame_index) const override {
    RenderedView view;
    view.T_map_camera = CameraPose(T_map_base, mount);
    const FrameEffects fx = options_.difficulty == Difficulty::kClean
                                ? FrameEffects{}
                                : DrawFrameEffects(params_, options_.seed, frame_index);
    ShadingOptions shading;
    shading.exposure = static_cast<float>(fx.exposure);
    shading.light_falloff = static_cast<float>(params_.light_falloff);
    shading.want_depth = options_.render_depth;
    shading.count_mask = count_mask_;
    RasterResult raster;
    RasterizeScene(scene_, view.T_map_camera, canvas_, shading, &raster);
    view.texts = GroundTruth(view.T_map_camera, raster);

    if (map1_.empty()) {
      view.bgr = raster.bgr;
      if (options_.render_depth) view.depth_m = raster.depth_m;
    } else {
      cv::remap(raster.bgr, view.bgr, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      if (options_.render_depth) {
        cv::remap(raster.depth_m, view.depth_m, map_x_, map_y_, cv::INTER_NEAREST,
                  cv::BORDER_CONSTANT);
      }
    }
    ApplyMotionBlur(fx.blur_length_px, fx.blur_angle_rad, &view.bgr);
    ApplyVignetteAndNoise(vignette_, noise_table_, fx.noise_seed, &view.bgr);
    // A codec failure leaves the frame uncompressed; it cannot happen for a
    // valid 8-bit image, so it is not worth failing the render for.
    ApplyJpeg(params_.jpeg_quality, &view.bgr).IgnoreError();
    return view;
  }

 private:
  // The ideal canvas covers the undistorted positions of all output pixels;
  // each output pixel samples its own undistorted position.
  void SetUpDistortion() {
    const CameraIntrinsics& k = options_.intrinsics;
    const int W = k.width_px, H = k.height_px;
    std::vector<cv::Point2f> px;
    px.reserve(static_cast<size_t>(W) * H);
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) px.emplace_back(static_cast<float>(u), static_cast<float>(v));
    }
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const std::vector<double> D = {k.k1, k.k2, k.p1, k.p2, k.k3};
    std::vector<cv::Point2f> und;
    cv::undistortPoints(
        px, und, K, D, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (cv::Point2f& p : und) {
      p = cv::Point2f(static_cast<float>(k.fx * p.x + k.cx), static_cast<float>(k.fy * p.y + k.cy));
      u0 = std::min<double>(u0, p.x), u1 = std::max<double>(u1, p.x);
      v0 = std::min<double>(v0, p.y), v1 = std::max<double>(v1, p.y);
    }
    // Strong barrel distortion can send corners very far out: cap the canvas.
    u0 = std::max(u0, -1.0 * W), u1 = std::min(u1, 2.0 * W);
    v0 = std::max(v0, -1.0 * H), v1 = std::min(v1, 2.0 * H);
    const int ox = static_cast<int>(std::floor(u0)) - 2, oy = static_cast<int>(std::floor(v0)) - 2;
    canvas_.width = static_cast<int>(std::ceil(u1)) + 3 - ox;
    canvas_.height = static_cast<int>(std::ceil(v1)) + 3 - oy;
    canvas_.cx = k.cx - ox;
    canvas_.cy = k.cy - oy;
    map_x_.create(H, W, CV_32F);
    map_y_.create(H, W, CV_32F);
    count_mask_ = cv::Mat(canvas_.height, canvas_.width, CV_8U, cv::Scalar(0));
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const cv::Point2f& p = und[static_cast<size_t>(v) * W + u];
        const float x = p.x - ox, y = p.y - oy;
        map_x_.at<float>(v, u) = x;
        map_y_.at<float>(v, u) = y;
        const int ix = static_cast<int>(std::lround(x)), iy = static_cast<int>(std::lround(y));
        if (ix >= 0 && iy >= 0 && ix < canvas_.width && iy < canvas_.height)
          count_mask_.at<uint8_t>(iy, ix) = 1;
      }
    }
    // Where the distorted image magnifies, output pixels skip canvas pixels:
    // close the gaps so the counted region is solid.
    cv::morphologyEx(count_mask_, count_mask_, cv::MORPH_CLOSE, cv::Mat::ones(5, 5, CV_8U));
    cv::convertMaps(map_x_, map_y_, map1_, map2_, CV_16SC2);
  }

  std::vector<VisibleText> GroundTruth(const Eigen::Isometry3d& T_map_camera,
                                       const RasterResult& raster) const {
    std::vector<VisibleText> texts;
    const Eigen::Isometry3d T_camera_map = T_map_camera.inverse();
    for (size_t i = 2; i < scene_.surfaces.size(); ++i) {
      const Surface& s = scene_.surfaces[i];
      if (s.role != SurfaceRole::kPlate && s.role != SurfaceRole::kSign) continue;
      const int count = raster.text_pixels[i];
      if (count <= 0) continue;
      const Eigen::Vector3d corners[4] = {s.origin + s.v_len_m * s.v,
                                          s.origin + s.u_len_m * s.u + s.v_len_m * s.v,
                                          s.origin + s.u_len_m * s.u, s.origin};
      VisibleText t;
      bool in_front = true;
      for (const Eigen::Vector3d& c : corners) {
        const Eigen::Vector3d p = T_camera_map * c;
        if (p.z() <= kNearPlaneM) in_front = false;
        if (in_front) t.corners_px.push_back(ProjectDistorted(options_.intrinsics, p));
      }
      if (!in_front) continue;
      t.source =
          s.role == SurfaceRole::kPlate ? VisibleText::Source::kPlate : VisibleText::Source::kSign;
      t.index = s.text_index;
      t.lines = s.role == SurfaceRole::kPlate ? world_.doors[s.text_index].plate->lines
                                              : world_.signs[s.text_index].lines;
      const Eigen::Vector3d centre = s.origin + 0.5 * s.u_len_m * s.u + 0.5 * s.v_len_m * s.v;
      t.distance_m = (centre - T_map_camera.translation()).norm();
      const double area = PolygonArea(ProjectSurface(s, T_camera_map, canvas_));
      t.visible_fraction = std::min(1.0, count / std::max(1.0, area));
      texts.push_back(std::move(t));
    }
    return texts;
  }

  World world_;
  CameraOptions options_;
  Scene scene_;
  DegradationParams params_;
  PinholeCanvas canvas_;
  cv::Mat map_x_, map_y_, map1_, map2_;  // output pixel → canvas position
  cv::Mat count_mask_;                   // canvas pixels that reach the output
  cv::Mat vignette_;
  std::vector<int16_t> noise_table_;
};

}  // namespace

absl::Status CameraOptions::Validate() const {
  const CameraIntrinsics& k = intrinsics;
  if (k.width_px < 1 || k.width_px > 8192)
    return FieldError("intrinsics.width_px", "must be in [1, 8192]", k.width_px);
  if (k.height_px < 1 || k.height_px > 8192) {
    return FieldError("intrinsics.height_px", "must be in [1, 8192]", k.height_px);
  }
  if (!(k.fx > 0) || !std::isfinite(k.fx))
    return FieldError("intrinsics.fx", "must be > 0 and finite", k.fx);
  if (!(k.fy > 0) || !std::isfinite(k.fy))
    return FieldError("intrinsics.fy", "must be > 0 and finite", k.fy);
  if (!std::isfinite(k.cx)) return FieldError("intrinsics.cx", "must be finite", k.cx);
  if (!std::isfinite(k.cy)) return FieldError("intrinsics.cy", "must be finite", k.cy);
  for (const auto& [name, value] :
       {std::pair{"intrinsics.k1", k.k1}, std::pair{"intrinsics.k2", k.k2},
        std::pair{"intrinsics.p1", k.p1}, std::pair{"intrinsics.p2", k.p2},
        std::pair{"intrinsics.k3", k.k3}}) {
    if (!std::isfinite(value)) return FieldError(name, "must be finite", value);
  }
  if (!(wall_texture_px_per_m >= 16 && wall_texture_px_per_m <= 1024)) {
    return FieldError("wall_texture_px_per_m", "must be in [16, 1024]", wall_texture_px_per_m);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<CameraRenderer>> CameraRenderer::Create(
    const World& world, const CameraOptions& options) {
  if (absl::Status st = options.Validate(); !st.ok()) return st;
  if (absl::Status st = ValidateWorld(world); !st.ok()) return st;
  SceneOptions scene_options;
  scene_options.wall_px_per_m = options.wall_texture_px_per_m;
  scene_options.font_dirs = options.font_dirs;
  absl::StatusOr<Scene> scene = BuildScene(world, scene_options);
  if (!scene.ok()) return scene.status();
  try {
    return std::unique_ptr<CameraRenderer>(
        new CameraRendererImpl(world, options, *std::move(scene)));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("camera set-up: ", e.what()));
  }
}

Eigen::Isometry3d CameraRenderer::CameraPose(const Pose2D& T_map_base, const CameraMount& mount) {
  Eigen::Isometry3d T_map_b = Eigen::Isometry3d::Identity();
  T_map_b.translate(Eigen::Vector3d(T_map_base.x_m, T_map_base.y_m, 0.0));
  T_map_b.rotate(Eigen::AngleAxisd(T_map_base.yaw_rad, Eigen::Vector3d::UnitZ()));
  Eigen::Isometry3d T_base_body = Eigen::Isometry3d::Identity();
  T_base_body.translate(Eigen::Vector3d(mount.x_m, mount.y_m, mount.height_m));
  T_base_body.rotate(Eigen::AngleAxisd(mount.pan_rad, Eigen::Vector3d::UnitZ()));
  T_base_body.rotate(Eigen::AngleAxisd(-mount.tilt_rad, Eigen::Vector3d::UnitY()));
  Eigen::Matrix3d R_body_optical;
  R_body_optical << 0, 0, 1,  //
      -1, 0, 0,               //
      0, -1, 0;
  Eigen::Isometry3d T_body_optical = Eigen::Isometry3d::Identity();
  T_body_optical.linear() = R_body_optical;
  return T_map_b * T_base_body * T_body_optical;
}

FacingDoor PanTowardNearestPlate(const World& world, const Pose2D& T_map_base,
                                 const CameraMount& mount) {
  FacingDoor best;
  double best_d = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d robot(T_map_base.x_m, T_map_base.y_m);
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& d = world.doors[i];
    if (!d.plate) continue;
    const double dist = (d.center - robot).norm();
    if (dist >= best_d) continue;
    best_d = dist;
    const Eigen::Vector2d t(-d.normal.y(), d.normal.x());
    const Eigen::Vector2d plate = d.center + d.plate->offset_m * t;
    // The pan turns the camera about its own mount point.
    const Eigen::Vector2d in_base =
        T_map_base.Inverse().Apply(plate) - Eigen::Vector2d(mount.x_m, mount.y_m);
    best.door_index = static_cast<int>(i);
    best.pan_rad = std::atan2(in_base.y(), in_base.x());
  }
  return best;
}

}  // namespace signmap::sim
