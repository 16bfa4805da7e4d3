#include "libs/vision/matching_eval.h"

#include <algorithm>
#include <Eigen/SVD>
#include <ctime>
#include <cmath>
#include <map>
#include <optional>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/datasets/tum_rgbd.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"

namespace signmap::vision {
namespace {

double MsSince(double t0_ms) { return ThreadCpuMs() - t0_ms; }

bool ValidDepth(float z, const CorrespondenceOptions& o) {
  return std::isfinite(z) && z >= o.min_depth_m && z <= o.max_depth_m;
}

double Tolerance(double z, const CorrespondenceOptions& o) {
  return o.depth_tolerance_abs_m + o.depth_tolerance_rel * z;
}

// Depth at the pixel nearest (x, y) if it and its 3×3 neighbourhood are valid
// and smooth (max − min within the tolerance), else NaN.
float SmoothDepthAt(const cv::Mat& depth, double x, double y, const CorrespondenceOptions& o) {
  const int u = static_cast<int>(std::lround(x)), v = static_cast<int>(std::lround(y));
  if (u < 1 || v < 1 || u + 1 >= depth.cols || v + 1 >= depth.rows) return NAN;
  float lo = INFINITY, hi = -INFINITY;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const float z = depth.at<float>(v + dv, u + du);
      if (!ValidDepth(z, o)) return NAN;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  const float z = depth.at<float>(v, u);
  return hi - lo <= Tolerance(z, o) ? z : NAN;
}

// Full plumb_bob projection of a point in the optical frame (z > 0), as
// cv::projectPoints.
Eigen::Vector2d Project(const CameraIntrinsics& k, const Eigen::Vector3d& p) {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k.k1 + r2 * (k.k2 + r2 * k.k3));
  const double xd = x * radial + 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y;
  return {k.fx * xd + k.cx, k.fy * yd + k.cy};
}

// Normalised image coordinates (x_n, y_n) of a raw pixel: the inverse of the
// plumb_bob model by cv::undistortPoints, iterated to 1e-10 (the default 5
// iterations leave ~0.1 px near the corners of the strongly distorted
// Kinect fr1 images, k3 = 1.16).
Eigen::Vector2d Unproject(const CameraIntrinsics& k, const cv::Point2f& px) {
  if (!k.HasDistortion()) return {(px.x - k.cx) / k.fx, (px.y - k.cy) / k.fy};
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Matx<double, 1, 5> d(k.k1, k.k2, k.p1, k.p2, k.k3);
  std::vector<cv::Point2d> in = {cv::Point2d(px.x, px.y)}, out;
  cv::undistortPoints(in, out, K, d, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-10));
  return {out[0].x, out[0].y};
}

absl::Status CheckView(const RgbdView& v, const CameraIntrinsics& k, const char* which) {
  if (v.depth_m.type() != CV_32FC1 || v.depth_m.cols != k.width_px || v.depth_m.rows != k.height_px)
    return absl::InvalidArgumentError(absl::StrCat("view ", which, ": depth must be CV_32FC1 ",
                                                   k.width_px, "x", k.height_px));
  return absl::OkStatus();
}

// Identifies an extractor configuration, so methods sharing one extract once.
std::string ExtractorKey(const OrbExtractorOptions& o) {
  return absl::StrCat(static_cast<int>(o.threshold_mode), "/", o.fixed_threshold, "/", o.alpha,
                      "/", o.min_threshold, "/", o.max_threshold, "/", o.num_features, "/",
                      o.scale_factor, "/", o.num_levels, "/", o.cell_size_px, "/",
                      o.fallback_ratio, "/", o.fallback_floor);
}

// Ground truth at `stamp_s`: linear position and slerp between the bracketing
// poses, each within max_gap_s.
std::optional<Eigen::Isometry3d> InterpolatePose(const std::vector<datasets::StampedPose3D>& gt,
                                                 double stamp_s, double max_gap_s) {
  auto it = std::upper_bound(gt.begin(), gt.end(), stamp_s,
                             [](double t, const datasets::StampedPose3D& p) { return t < p.stamp_s; });
  if (it == gt.begin() || it == gt.end()) return std::nullopt;
  const datasets::StampedPose3D& p1 = *it;
  const datasets::StampedPose3D& p0 = *(it - 1);
  if (stamp_s - p0.stamp_s > max_gap_s || p1.stamp_s - stamp_s > max_gap_s) return std::nullopt;
  const double span = p1.stamp_s - p0.stamp_s;
  const double s = span > 0 ? (stamp_s - p0.stamp_s) / span : 0.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = p0.orientation.slerp(s, p1.orientation).normalized().toRotationMatrix();
  T.translation() = (1 - s) * p0.position_m + s * p1.position_m;
  return T;
}

}  // namespace

Correspondence PredictCorrespondence(const ViewPair& pair, const CameraIntrinsics& k,
                                     const cv::Point2f& pixel_a,
                                     const CorrespondenceOptions& o) {
  Correspondence c;
  const float z_a = SmoothDepthAt(pair.a.depth_m, pixel_a.x, pixel_a.y, o);
  if (!std::isfinite(z_a)) return c;  // kNoDepth
  const Eigen::Vector2d n = Unproject(k, pixel_a);
  const Eigen::Vector3d X_a(z_a * n.x(), z_a * n.y(), z_a);
  const Eigen::Vector3d X_b = pair.b.T_world_camera.inverse() * (pair.a.T_world_camera * X_a);
  c.status = CorrespondenceStatus::kOutOfView;
  if (X_b.z() <= 1e-3) return c;
  c.depth_b_m = X_b.z();
  c.pixel_b = Project(k, X_b);
  if (!(c.pixel_b.x() >= -0.5 && c.pixel_b.y() >= -0.5 && c.pixel_b.x() < k.width_px - 0.5 &&
        c.pixel_b.y() < k.height_px - 0.5))
    return c;
  const float z_b = pair.b.depth_m.at<float>(static_cast<int>(std::lround(c.pixel_b.y())),
                                             static_cast<int>(std::lround(c.pixel_b.x())));
  c.status = CorrespondenceStatus::kVisible;
  if (ValidDepth(z_b, o)) {
    c.depth_checked_b = true;
    if (std::abs(z_b - c.depth_b_m) > Tolerance(c.depth_b_m, o))
      c.status = CorrespondenceStatus::kOccluded;
  }
  return c;
}

absl::StatusOr<std::vector<MatchCheck>> CheckMatches(const ViewPair& pair,
                                                     const CameraIntrinsics& intrinsics,
                                                     const std::vector<cv::KeyPoint>& keypoints_a,
                                                     const std::vector<cv::KeyPoint>& keypoints_b,
                                                     const std::vector<cv::DMatch>& matches,
                                                     const CorrespondenceOptions& options) {
  if (!intrinsics.IsCalibrated()) return absl::InvalidArgumentError("CheckMatches: uncalibrated");
  if (absl::Status s = CheckView(pair.a, intrinsics, "a"); !s.ok()) return s;
  if (absl::Status s = CheckView(pair.b, intrinsics, "b"); !s.ok()) return s;
  std::vector<MatchCheck> out;
  out.reserve(matches.size());
  for (const cv::DMatch& m : matches) {
    if (m.queryIdx < 0 || m.queryIdx >= static_cast<int>(keypoints_a.size()) || m.trainIdx < 0 ||
        m.trainIdx >= static_cast<int>(keypoints_b.size()))
      return absl::InvalidArgumentError("CheckMatches: match index out of range");
    const Correspondence c =
        PredictCorrespondence(pair, intrinsics, keypoints_a[m.queryIdx].pt, options);
    MatchCheck check;
    check.status = c.status;
    if (c.status == CorrespondenceStatus::kVisible) {
      const cv::Point2f& pb = keypoints_b[m.trainIdx].pt;
      check.error_px = std::hypot(c.pixel_b.x() - pb.x, c.pixel_b.y() - pb.y);
    }
    out.push_back(check);
  }
  return out;
}

std::vector<MethodSpec> Table3Methods(int k) {
  const OrbExtractorOptions g = GOrbExtractorOptions(), i = IOrbExtractorOptions();
  MatcherOptions bf = GOrbMatcherOptions();
  MatcherOptions plain = bf;
  plain.rough.cross_check = false;
  MatcherOptions ratio = bf;
  ratio.rough.ratio = 0.8;
  MatcherOptions full = IOrbMatcherOptions();
  full.constraints.k = k;
  MatcherOptions eq3 = full;
  eq3.constraints.affine_constraint = false;
  OrbExtractorOptions unclamped = i;
  unclamped.max_threshold = 254;
  OrbExtractorOptions no_fallback = i;
  no_fallback.fallback_ratio = 0.0;
  MatcherOptions eq45 = full;
  eq45.constraints.geometric_constraint = false;
  return {
      {"G-ORB", g, bf},           {"G-ORB bf", g, plain},    {"G-ORB ratio", g, ratio},
      {"I-ORB eq2", i, bf},       {"I-ORB eq2+3", i, eq3},   {"I-ORB eq2+4-5", i, eq45},
      {"I-ORB", i, full},         {"I-ORB no clamp", unclamped, full},
      {"I-ORB no fallback", no_fallback, full},
      {"G-ORB+constr.", g, full},
  };
}

absl::StatusOr<std::vector<MatchingStats>> EvaluateMatching(const std::vector<ViewPair>& pairs,
                                                            const CameraIntrinsics& intrinsics,
                                                            const std::vector<MethodSpec>& methods,
                                                            const EvalOptions& options) {
  std::map<std::string, std::unique_ptr<OrbExtractor>> extractors;
  std::vector<std::unique_ptr<FeatureMatcher>> matchers;
  std::vector<MatchingStats> stats(methods.size());
  std::vector<int64_t> extractions(methods.size(), 0);
  for (size_t m = 0; m < methods.size(); ++m) {
    const std::string key = ExtractorKey(methods[m].extractor);
    if (!extractors.count(key)) {
      absl::StatusOr<std::unique_ptr<OrbExtractor>> e = CreateOrbExtractor(methods[m].extractor);
      if (!e.ok()) return e.status();
      extractors[key] = *std::move(e);
    }
    absl::StatusOr<std::unique_ptr<FeatureMatcher>> mt = CreateFeatureMatcher(methods[m].matcher);
    if (!mt.ok()) return mt.status();
    matchers.push_back(*std::move(mt));
    stats[m].method = methods[m].name;
    stats[m].thresholds_px = options.thresholds_px;
    stats[m].correct.assign(options.thresholds_px.size(), 0);
  }
  for (const ViewPair& pair : pairs) {
    // Extract once per configuration; every method using it is charged the time.
    std::map<std::string, std::pair<OrbFeatures, OrbFeatures>> features;
    std::map<std::string, double> extract_ms;
    for (const auto& [key, extractor] : extractors) {
      const double t0 = ThreadCpuMs();
      absl::StatusOr<OrbFeatures> fa = extractor->Extract(pair.a.image);
      if (!fa.ok()) return fa.status();
      absl::StatusOr<OrbFeatures> fb = extractor->Extract(pair.b.image);
      if (!fb.ok()) return fb.status();
      extract_ms[key] = MsSince(t0);
      features[key] = {*std::move(fa), *std::move(fb)};
    }
    for (size_t m = 0; m < methods.size(); ++m) {
      const std::string key = ExtractorKey(methods[m].extractor);
      const auto& [fa, fb] = features[key];
      ConstraintReport report;
      const double t0 = ThreadCpuMs();
      absl::StatusOr<std::vector<cv::DMatch>> matches = matchers[m]->Match(fa, fb, &report);
      const double match_ms = MsSince(t0);
      if (!matches.ok()) return matches.status();
      absl::StatusOr<std::vector<MatchCheck>> checks = CheckMatches(
          pair, intrinsics, fa.keypoints, fb.keypoints, *matches, options.correspondence);
      if (!checks.ok()) return checks.status();
      MatchingStats& s = stats[m];
      ++s.pairs;
      s.keypoints += fa.keypoints.size() + fb.keypoints.size();
      s.rough_matches += report.rough;
      s.matches += matches->size();
      s.extract_ms_per_frame += extract_ms[key];
      s.mean_fast_threshold += fa.fast_threshold + fb.fast_threshold;
      s.match_ms_per_pair += match_ms;
      extractions[m] += 2;
      for (const MatchCheck& c : *checks) {
        if (c.status == CorrespondenceStatus::kNoDepth) {
          ++s.no_depth;
          continue;
        }
        ++s.evaluated;
        for (size_t t = 0; t < options.thresholds_px.size(); ++t)
          s.correct[t] += c.CorrectAt(options.thresholds_px[t]);
      }
    }
  }
  for (size_t m = 0; m < stats.size(); ++m) {
    if (extractions[m] > 0) {
      stats[m].extract_ms_per_frame /= extractions[m];
      stats[m].mean_fast_threshold /= extractions[m];
    }
    if (stats[m].pairs > 0) stats[m].match_ms_per_pair /= stats[m].pairs;
  }
  return stats;
}

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

GroundTruthRefinement RefineRotationWithSift(ViewPair* pair, const CameraIntrinsics& k,
                                             const RefinementOptions& options,
                                             const CorrespondenceOptions& correspondence) {
  GroundTruthRefinement r;
  std::vector<Eigen::Vector3d> predicted, observed;  // unit bearings in b
  try {
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create(1500);
    std::vector<cv::KeyPoint> ka, kb;
    cv::Mat da, db;
    sift->detectAndCompute(pair->a.image, cv::noArray(), ka, da);
    sift->detectAndCompute(pair->b.image, cv::noArray(), kb, db);
    if (ka.empty() || kb.size() < 2) return r;
    std::vector<std::vector<cv::DMatch>> knn;
    cv::BFMatcher(cv::NORM_L2).knnMatch(da, db, knn, 2);
    for (const std::vector<cv::DMatch>& c : knn) {
      if (c.size() < 2 || !(c[0].distance < 0.7f * c[1].distance)) continue;
      const Correspondence p = PredictCorrespondence(*pair, k, ka[c[0].queryIdx].pt, correspondence);
      if (p.status != CorrespondenceStatus::kVisible) continue;
      const cv::Point2f pb(static_cast<float>(p.pixel_b.x()), static_cast<float>(p.pixel_b.y()));
      predicted.push_back(Unproject(k, pb).homogeneous().normalized());
      observed.push_back(Unproject(k, kb[c[0].trainIdx].pt).homogeneous().normalized());
    }
  } catch (const cv::Exception&) {
    return r;
  }
  auto errors = [&](const Eigen::Matrix3d& R) {
    std::vector<double> e(predicted.size());
    for (size_t i = 0; i < predicted.size(); ++i)
      e[i] = (Project(k, R * predicted[i]) - Project(k, observed[i])).norm();
    return e;
  };
  auto median_below = [](std::vector<double> e, double limit) -> double {
    e.erase(std::remove_if(e.begin(), e.end(), [&](double x) { return !(x < limit); }), e.end());
    if (e.empty()) return NAN;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  r.median_error_before_px = median_below(errors(R), 10.0);
  for (double gate_px : {10.0, 6.0, 4.0}) {
    const std::vector<double> e = errors(R);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    int n = 0;
    for (size_t i = 0; i < e.size(); ++i) {
      if (e[i] < gate_px) {
        H += predicted[i] * observed[i].transpose();
        ++n;
      }
    }
    if (n < options.min_inliers) return r;
    // Kabsch: the rotation R minimising Σ‖observed − R·predicted‖².
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() > 0 ? 1 : -1;
    R = svd.matrixV() * D * svd.matrixU().transpose();
  }
  const std::vector<double> e = errors(R);
  r.inliers = static_cast<int>(std::count_if(e.begin(), e.end(), [](double x) { return x < 4.0; }));
  r.median_error_after_px = median_below(e, 10.0);
  r.correction_deg = Eigen::AngleAxisd(R).angle() * 180 / M_PI;
  if (r.inliers < options.min_inliers || r.correction_deg > options.max_correction_deg) return r;
  // X_b' = R·X_b = R·T_b_world·X_world, so T_world_b' = T_world_b·R⁻¹.
  Eigen::Isometry3d dR = Eigen::Isometry3d::Identity();
  dR.linear() = R.transpose();
  pair->b.T_world_camera = pair->b.T_world_camera * dR;
  r.applied = true;
  return r;
}

CameraIntrinsics TumFreiburg1Intrinsics() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = 517.3;
  k.fy = 516.5;
  k.cx = 318.6;
  k.cy = 255.3;
  k.k1 = 0.2624;
  k.k2 = -0.9531;
  k.p1 = -0.0054;
  k.p2 = 0.0026;
  k.k3 = 1.1633;
  return k;
}

absl::StatusOr<std::vector<ViewPair>> LoadTumPairs(const std::string& folder, int num_pairs,
                                                   int gap, double groundtruth_time_offset_s) {
  if (gap < 1) return absl::InvalidArgumentError("LoadTumPairs: gap must be >= 1");
  if (num_pairs < 1) return absl::InvalidArgumentError("LoadTumPairs: num_pairs must be >= 1");
  absl::StatusOr<datasets::TumRgbdSequence> seq = datasets::ReadTumRgbdSequence(folder);
  if (!seq.ok()) return seq.status();
  // Frames with an interpolated ground-truth pose.
  std::vector<std::pair<size_t, Eigen::Isometry3d>> posed;
  for (size_t i = 0; i < seq->frames.size(); ++i) {
    std::optional<Eigen::Isometry3d> T =
        InterpolatePose(seq->groundtruth,
                        seq->frames[i].rgb_stamp_s + groundtruth_time_offset_s, 0.05);
    if (T) posed.emplace_back(i, *T);
  }
  if (static_cast<int>(posed.size()) <= gap)
    return absl::FailedPreconditionError(
        absl::StrCat("LoadTumPairs: ", posed.size(), " posed frames, gap ", gap));
  const int last_start = static_cast<int>(posed.size()) - 1 - gap;
  const int n = std::min(num_pairs, last_start + 1);
  auto load = [&](size_t p) -> absl::StatusOr<RgbdView> {
    const datasets::TumRgbdFrame& f = seq->frames[posed[p].first];
    RgbdView v;
    absl::StatusOr<cv::Mat> rgb = datasets::LoadRgb(f);
    if (!rgb.ok()) return rgb.status();
    absl::StatusOr<cv::Mat> depth = datasets::LoadDepthMeters(f, seq->depth_scale_per_m);
    if (!depth.ok()) return depth.status();
    v.image = *std::move(rgb);
    v.depth_m = *std::move(depth);
    v.T_world_camera = posed[p].second;
    v.stamp_s = f.rgb_stamp_s;
    return v;
  };
  std::vector<ViewPair> pairs;
  for (int i = 0; i < n; ++i) {
    const size_t start = n > 1 ? static_cast<size_t>(std::lround(1.0 * i * last_start / (n - 1))) : 0;
    ViewPair pair;
    absl::StatusOr<RgbdView> a = load(start);
    if (!a.ok()) return a.status();
    absl::StatusOr<RgbdView> b = load(start + gap);
    if (!b.ok()) return b.status();
    pair.a = *std::move(a);
    pair.b = *std::move(b);
    pair.label = absl::StrCat("tum ", posed[start].first, "->", posed[start + gap].first);
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

absl::StatusOr<std::vector<ViewPair>> RenderSimPairs(const SimPairOptions& options,
                                                     CameraIntrinsics* intrinsics) {
  if (options.num_pairs < 1 || options.gap < 1)
    return absl::InvalidArgumentError("RenderSimPairs: num_pairs and gap must be >= 1");
  absl::StatusOr<sim::World> world = sim::BuiltinWorld(options.world);
  if (!world.ok()) return world.status();
  sim::CameraOptions camera;
  camera.difficulty = sim::Difficulty::kEasy;
  camera.render_depth = true;
  camera.seed = options.seed;
  absl::StatusOr<std::unique_ptr<sim::CameraRenderer>> renderer =
      sim::CameraRenderer::Create(*world, camera);
  if (!renderer.ok()) return renderer.status();
  if (intrinsics != nullptr) *intrinsics = camera.intrinsics;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const sim::CameraMount mount;
  std::vector<ViewPair> pairs;
  for (int i = 0; i < options.num_pairs; ++i) {
    // hotel5's corridor runs along +x over [0, 45] with the midline y = 0 and
    // walls at ±0.925: two thirds of the views look along the corridor
    // (±35°), one third at a wall (±90° ± 35°).
    Pose2D a;
    a.x_m = 4.0 + 37.0 * unit(rng);
    a.y_m = -0.35 + 0.7 * unit(rng);
    const double pick = unit(rng);
    const double base = pick < 1.0 / 3 ? 0.0 : pick < 2.0 / 3 ? M_PI : (unit(rng) < 0.5 ? 1 : -1) * M_PI / 2;
    a.yaw_rad = Pose2D::NormalizeAngle(base + (unit(rng) - 0.5) * 2 * 35.0 * M_PI / 180);
    // The second view: travel along the corridor axis (never into a wall),
    // drift left, and turn.
    const double along = base == M_PI ? -1.0 : 1.0;
    const double turn_sign = unit(rng) < 0.5 ? 1.0 : -1.0;
    Pose2D b = a;
    b.x_m += along * 0.10 * options.gap;
    b.y_m = std::clamp(a.y_m + 0.03 * options.gap * turn_sign, -0.5, 0.5);
    b.yaw_rad = Pose2D::NormalizeAngle(a.yaw_rad + turn_sign * 3.0 * M_PI / 180 * options.gap);
    const sim::RenderedView va = (*renderer)->Render(a, mount, 2 * i);
    const sim::RenderedView vb = (*renderer)->Render(b, mount, 2 * i + 1);
    ViewPair pair;
    pair.a = {va.bgr, va.depth_m, va.T_map_camera, 0.0};
    pair.b = {vb.bgr, vb.depth_m, vb.T_map_camera, 0.0};
    pair.label = absl::StrFormat("sim %s (%.2f, %.2f, %.0f deg) gap %d", options.world, a.x_m,
                                 a.y_m, a.yaw_rad * 180 / M_PI, options.gap);
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

std::string MarkdownTable(const std::string& title, const std::vector<MatchingStats>& stats) {
  std::string out = absl::StrCat("### ", title, "\n\n");
  std::string thr_cols, thr_rule;
  if (!stats.empty()) {
    for (double t : stats[0].thresholds_px) {
      absl::StrAppendFormat(&thr_cols, " acc @%gpx |", t);
      thr_rule += " ---: |";
    }
  }
  absl::StrAppend(&out, "| method | pairs | keypoints/frame | rough/pair | matches/pair | no depth |"
                        " evaluated |", thr_cols, " paper Table 3 | FAST t | extract ms/frame | match ms/pair |\n",
                  "| --- | ---: | ---: | ---: | ---: | ---: | ---: |", thr_rule,
                  " ---: | ---: | ---: | ---: |\n");
  for (const MatchingStats& s : stats) {
    const double pairs = std::max(1, s.pairs);
    std::string paper = "—";
    if (s.method == "G-ORB") paper = "56.6 %";
    if (s.method == "I-ORB") paper = "99.8 %";
    absl::StrAppendFormat(&out, "| %s | %d | %.0f | %.0f | %.0f | %d | %d |", s.method, s.pairs,
                          s.keypoints / (2 * pairs), s.rough_matches / pairs, s.matches / pairs,
                          s.no_depth, s.evaluated);
    for (size_t t = 0; t < s.thresholds_px.size(); ++t)
      absl::StrAppendFormat(&out, " %.1f %% |", 100.0 * s.Accuracy(t));
    absl::StrAppendFormat(&out, " %s | %.1f | %.1f | %.2f |\n", paper, s.mean_fast_threshold,
                          s.extract_ms_per_frame,
                          s.match_ms_per_pair);
  }
  return out;
}

}  // namespace signmap::vision
