// Corridor features (see the header for the definitions). The steps:
//  1. classify the beams (REP-117), build points and the wall length each
//     point stands for (half the distance to its neighbours, capped);
//  2. corridor axis: a 1° orientation sweep scoring how concentrated the
//     points' projections on the normal are (Σ bin², like a Hough peak), the
//     candidate closest to the prior, refined by a joint fit of two parallel
//     lines;
//  3. walls: per side the y′ histogram peak with the most wall length;
//  4. side profiles: every beam on a side labelled W (on the wall line),
//     R (behind it by up to a door depth), O (deeper, or no return where the
//     wall would have been in range), F (in front of it) or X (no return along
//     the axis: no information); runs of non-W beams holding R/O are gaps;
//  5. invalid regions (eqs 5–7), end walls, classification.
#include "libs/laser/corridor_features.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/laser/scan_points.h"

namespace signmap::laser {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHistogramBinM = 0.04;  // orientation sweep: projection bins
constexpr double kWallBinM = 0.02;       // wall offset histogram
constexpr double kMaxPointWeightM = 0.3;

double Wrap(double a) { return Pose2D::NormalizeAngle(a); }

// Maps a line direction to (−π/2, π/2].
double AxisRange(double a) {
  a = Wrap(a);
  if (a > M_PI / 2) a -= M_PI;
  if (a <= -M_PI / 2) a += M_PI;
  return a;
}

struct Beam {
  int index = 0;
  double angle = 0;  // sensor frame
  BeamKind kind = BeamKind::kError;
  double range = 0;
  Eigen::Vector2d p{0, 0};  // sensor frame (valid beams)
  double weight = 0;        // wall length represented [m]
};

std::vector<Beam> MakeBeams(const LaserScan& scan) {
  const int n = static_cast<int>(scan.ranges_m.size());
  std::vector<Beam> beams(n);
  for (int i = 0; i < n; ++i) {
    Beam& b = beams[i];
    b.index = i;
    b.angle = scan.BeamAngle(i);
    b.kind = ClassifyBeam(scan, i);
    b.range = scan.ranges_m[i];
    if (b.kind == BeamKind::kValid)
      b.p = {b.range * std::cos(b.angle), b.range * std::sin(b.angle)};
  }
  const bool full = IsFullTurn(scan);
  for (int i = 0; i < n; ++i) {
    Beam& b = beams[i];
    if (b.kind != BeamKind::kValid) continue;
    double sum = 0;
    int count = 0;
    for (int d : {-1, 1}) {
      int j = i + d;
      if (full) j = (j + n) % n;
      if (j < 0 || j >= n || beams[j].kind != BeamKind::kValid) continue;
      sum += (beams[j].p - b.p).norm();
      ++count;
    }
    const double own = b.range * scan.angle_increment_rad;
    b.weight = std::min(count > 0 ? sum / count : own, kMaxPointWeightM);
  }
  return beams;
}

// Concentration of the points' offsets along the normal of direction theta.
double OrientationScore(const std::vector<const Beam*>& pts, double theta, double reach,
                        std::vector<double>* hist) {
  const Eigen::Vector2d normal(-std::sin(theta), std::cos(theta));
  const int nb = static_cast<int>(2 * reach / kHistogramBinM) + 3;
  hist->assign(nb, 0.0);
  for (const Beam* b : pts) {
    const int k = static_cast<int>((normal.dot(b->p) + reach) / kHistogramBinM);
    if (k >= 0 && k < nb) (*hist)[k] += b->weight;
  }
  double score = 0;
  for (int k = 0; k + 1 < nb; ++k) {
    const double s = (*hist)[k] + (*hist)[k + 1];
    score += s * s;
  }
  return score;
}

// Axis candidates: orientation peaks scoring >= candidate_ratio of the best,
// closest to the prior first, each refined by parabolic interpolation.
std::vector<double> AxisCandidates(const std::vector<const Beam*>& pts, double prior,
                                   double candidate_ratio) {
  double reach = 0;
  for (const Beam* b : pts) reach = std::max(reach, b->p.norm());
  constexpr int kSteps = 180;
  std::vector<double> scores(kSteps), hist;
  for (int i = 0; i < kSteps; ++i)
    scores[i] = OrientationScore(pts, i * M_PI / kSteps, reach, &hist);
  const double best = *std::max_element(scores.begin(), scores.end());
  std::vector<std::pair<double, double>> found;  // (distance to prior, axis)
  for (int i = 0; i < kSteps; ++i) {
    const double a = scores[(i + kSteps - 1) % kSteps], b = scores[i], c = scores[(i + 1) % kSteps];
    if (!(b >= a && b > c) || b < candidate_ratio * best) continue;
    const double denom = a - 2 * b + c;
    const double shift = denom < 0 ? std::clamp(0.5 * (a - c) / denom, -0.5, 0.5) : 0.0;
    const double axis = AxisRange((i + shift) * M_PI / kSteps);
    found.push_back({std::abs(AxisRange(axis - prior)), axis});
  }
  std::sort(found.begin(), found.end());
  std::vector<double> out;
  for (const auto& f : found) out.push_back(f.second);
  if (out.empty()) out.push_back(AxisRange(prior));
  return out;
}

// Wall line on side s (+1 left, −1 right) in corridor-frame points q.
struct WallFit {
  bool ok = false;
  double offset = 0;   // distance of the line from the sensor [m]
  double support = 0;  // wall length on it [m]
};

WallFit FitWallOffset(const std::vector<Eigen::Vector2d>& q, const std::vector<const Beam*>& pts,
                      int s, const CorridorFeatureOptions& o) {
  const double top = o.max_corridor_width_m + 1.0;
  const int nb = static_cast<int>(top / kWallBinM) + 2;
  std::vector<double> h(nb, 0.0);
  for (size_t i = 0; i < q.size(); ++i) {
    const double depth = s * q[i].y();
    if (depth <= 0.05 || depth >= top || std::abs(q[i].x()) > o.wall_window_m) continue;
    h[static_cast<int>(depth / kWallBinM)] += pts[i]->weight;
  }
  int best = -1;
  double best_w = 0;
  for (int k = 1; k + 1 < nb; ++k) {
    const double w = h[k - 1] + h[k] + h[k + 1];
    if (w > best_w + 1e-12) best_w = w, best = k;
  }
  WallFit fit;
  if (best < 0) return fit;
  const double peak = (best + 0.5) * kWallBinM;
  double sw = 0, swy = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    const double depth = s * q[i].y();
    if (std::abs(depth - peak) > o.wall_tolerance_m || std::abs(q[i].x()) > o.wall_window_m)
      continue;
    sw += pts[i]->weight;
    swy += pts[i]->weight * depth;
  }
  fit.support = sw;
  fit.offset = sw > 0 ? swy / sw : peak;
  fit.ok = sw >= o.min_wall_support_m;
  return fit;
}

// Joint least-squares direction of the inliers of both walls: the correction
// [rad] to apply to the axis.
double RefineDirection(const std::vector<Eigen::Vector2d>& q, const std::vector<const Beam*>& pts,
                       const WallFit& left, const WallFit& right, double tol, double window) {
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (int s : {1, -1}) {
    const WallFit& f = s > 0 ? left : right;
    double sw = 0;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    std::vector<int> in;
    for (size_t i = 0; i < q.size(); ++i) {
      if (std::abs(s * q[i].y() - f.offset) > tol || std::abs(q[i].x()) > window) continue;
      in.push_back(static_cast<int>(i));
      sw += pts[i]->weight;
      mean += pts[i]->weight * q[i];
    }
    if (sw <= 0) return 0.0;
    mean /= sw;
    for (int i : in) scatter += pts[i]->weight * (q[i] - mean) * (q[i] - mean).transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(scatter);
  Eigen::Vector2d dir = es.eigenvectors().col(1);  // largest eigenvalue: along the walls
  if (dir.x() < 0) dir = -dir;
  const double delta = std::atan2(dir.y(), dir.x());
  return std::abs(delta) < 5.0 * M_PI / 180.0 ? delta : 0.0;
}

std::vector<Eigen::Vector2d> ToCorridorFrame(const std::vector<const Beam*>& pts, double axis) {
  const double c = std::cos(axis), s = std::sin(axis);
  std::vector<Eigen::Vector2d> q(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d& p = pts[i]->p;
    q[i] = {c * p.x() + s * p.y(), -s * p.x() + c * p.y()};
  }
  return q;
}

double Median(std::vector<double> v) {
  if (v.empty()) return kInf;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

enum class Label { kWall, kRecess, kOpen, kFront, kNone };

// Gaps in the wall on side s (+1 left).
void FindOpenings(const std::vector<Beam>& beams, double axis, int s, double wall, double d_max,
                  const CorridorFeatureOptions& o, std::vector<SideOpening>* out) {
  struct Ray {
    double abs_phi, cross_x, x, depth;
    Label label;
  };
  std::vector<Ray> rays;
  const double c = std::cos(axis), sn = std::sin(axis);
  const double recess_max = o.expected_door_depth_m + o.door_depth_tolerance_m;
  for (const Beam& b : beams) {
    const double phi = Wrap(b.angle - axis);
    if (s * phi <= 1e-6 || s * phi >= M_PI - 1e-6) continue;
    Ray r;
    r.abs_phi = std::abs(phi);
    r.cross_x = wall / std::tan(r.abs_phi);
    r.x = r.cross_x;
    r.depth = kInf;
    switch (b.kind) {
      case BeamKind::kValid: {
        const double x = c * b.p.x() + sn * b.p.y(), y = -sn * b.p.x() + c * b.p.y();
        r.x = x;
        r.depth = s * y - wall;
        if (r.depth < -o.wall_tolerance_m) {
          r.label = Label::kFront;
        } else if (r.depth <= o.wall_tolerance_m) {
          r.label = Label::kWall;
        } else if (r.depth <= recess_max) {
          r.label = Label::kRecess;
        } else {
          r.label = Label::kOpen;
        }
        break;
      }
      case BeamKind::kNoReturn:
        // Through a gap only if the wall would have been hit within range.
        r.label = wall / std::sin(r.abs_phi) < 0.95 * d_max ? Label::kOpen : Label::kNone;
        break;
      case BeamKind::kTooClose:
        r.label = Label::kFront;
        break;
      case BeamKind::kError:
        r.label = Label::kNone;
        break;
    }
    rays.push_back(r);
  }
  std::sort(rays.begin(), rays.end(),
            [](const Ray& a, const Ray& b) { return a.abs_phi < b.abs_phi; });  // ahead → behind
  const int n = static_cast<int>(rays.size());
  const size_t first_new = out->size();
  for (int i = 0; i < n;) {
    if (rays[i].label == Label::kWall) {
      ++i;
      continue;
    }
    int j = i;
    while (j < n && rays[j].label != Label::kWall) ++j;  // run [i, j)
    double hi = -kInf, lo = kInf;
    bool open = false;
    std::vector<double> recess;
    for (int k = i; k < j; ++k) {
      const Ray& r = rays[k];
      if (r.label != Label::kRecess && r.label != Label::kOpen) continue;
      hi = std::max(hi, r.cross_x);
      lo = std::min(lo, r.cross_x);
      if (r.label == Label::kOpen) open = true;
      if (r.label == Label::kRecess) recess.push_back(r.depth);
    }
    if (lo <= hi) {
      SideOpening g;
      g.side = s > 0 ? Side::kLeft : Side::kRight;
      double unc_front = kInf, unc_rear = kInf;
      g.end_m = hi;
      g.begin_m = lo;
      if (i > 0) {  // the wall return just ahead of the gap
        const double xw = rays[i - 1].x;
        g.end_m = 0.5 * (hi + std::max(xw, hi));
        unc_front = 0.5 * std::abs(xw - hi);
      }
      if (j < n) {  // the wall return just behind it
        const double xw = rays[j].x;
        g.begin_m = 0.5 * (lo + std::min(xw, lo));
        unc_rear = 0.5 * std::abs(xw - lo);
      }
      g.complete = i > 0 && j < n;
      g.extent_uncertainty_m = std::max(unc_front, unc_rear);
      g.open = open;
      if (open) {
        double deepest = 0;
        for (int k = i; k < j; ++k) {
          if (rays[k].label == Label::kOpen) deepest = std::max(deepest, rays[k].depth);
        }
        g.depth_m = deepest;
      } else {
        const double top = *std::max_element(recess.begin(), recess.end());
        std::vector<double> back;
        for (double d : recess) {
          if (d >= top - 0.03) back.push_back(d);
        }
        g.depth_m = Median(back);
      }
      const double width = g.Width();
      if (open && width >= o.junction_min_width_m) {
        g.kind = OpeningKind::kJunction;
      } else if (width >= o.door_min_width_m && width <= o.door_max_width_m &&
                 (open ||
                  std::abs(g.depth_m - o.expected_door_depth_m) <= o.door_depth_tolerance_m)) {
        g.kind = OpeningKind::kDoor;
      } else {
        g.kind = OpeningKind::kOther;
      }
      out->push_back(g);
    }
    i = j;
  }
  std::reverse(out->begin() + first_new, out->end());  // rear to front
}

std::vector<InvalidRegion> FindInvalidRegions(const std::vector<Beam>& beams,
                                              const LaserScan& scan) {
  const int n = static_cast<int>(beams.size());
  auto invalid = [&](int i) {
    return beams[i].kind == BeamKind::kNoReturn || beams[i].kind == BeamKind::kError;
  };
  const bool full = IsFullTurn(scan);
  std::vector<InvalidRegion> regions;
  int start = 0;
  if (full) {  // start at a valid beam so that a run across the seam is one run
    while (start < n && invalid(start)) ++start;
    if (start == n) {
      InvalidRegion r;
      r.num_beams = n;
      r.width_rad = n * scan.angle_increment_rad;
      regions.push_back(r);
      return regions;
    }
  }
  const int span = full ? n : n - start;
  for (int k = 0; k < span;) {
    const int i = (start + k) % n;
    if (!invalid(i)) {
      ++k;
      continue;
    }
    int len = 0;
    while (k + len < span && invalid((start + k + len) % n)) ++len;
    InvalidRegion r;
    r.first_beam = i;
    r.num_beams = len;
    r.width_rad = len * scan.angle_increment_rad;
    r.center_rad = Wrap(scan.angle_min_rad + (i + 0.5 * (len - 1)) * scan.angle_increment_rad);
    r.truncated = !full && (i == 0 || i + len == n);
    regions.push_back(r);
    k += len;
  }
  return regions;
}

// Distance along ±x′ to returns strictly between the wall lines.
double EndDistance(const std::vector<Eigen::Vector2d>& q, double wall_l, double wall_r, int dir) {
  const double margin = 0.1 * (wall_l + wall_r);
  std::vector<double> xs;
  for (const Eigen::Vector2d& p : q) {
    if (dir * p.x() > 0 && p.y() < wall_l - margin && p.y() > -wall_r + margin) {
      xs.push_back(dir * p.x());
    }
  }
  if (xs.size() < 3) return kInf;
  std::sort(xs.begin(), xs.end());
  xs.resize(std::min<size_t>(xs.size(), 5));
  return Median(xs);
}

}  // namespace

const char* PlaceClassName(PlaceClass c) {
  switch (c) {
    case PlaceClass::kUnknown:
      return "unknown";
    case PlaceClass::kCorridorMiddle:
      return "corridor_middle";
    case PlaceClass::kDoorArea:
      return "door_area";
    case PlaceClass::kCorridorEnd:
      return "corridor_end";
    case PlaceClass::kJunction:
      return "junction";
    case PlaceClass::kOpenArea:
      return "open_area";
  }
  return "unknown";
}

const char* SideName(Side s) { return s == Side::kLeft ? "left" : "right"; }

const char* OpeningKindName(OpeningKind k) {
  switch (k) {
    case OpeningKind::kDoor:
      return "door";
    case OpeningKind::kJunction:
      return "junction";
    case OpeningKind::kOther:
      return "other";
  }
  return "other";
}

absl::Status CorridorFeatureOptions::Validate() const {
  auto positive = [](const char* name, double v) -> absl::Status {
    if (std::isfinite(v) && v > 0) return absl::OkStatus();
    return absl::InvalidArgumentError(
        absl::StrCat("options.", name, ": must be > 0 (got ", v, ")"));
  };
  for (auto [name, v] :
       {std::pair<const char*, double>{"expected_door_depth_m", expected_door_depth_m},
        {"door_depth_tolerance_m", door_depth_tolerance_m},
        {"wall_tolerance_m", wall_tolerance_m},
        {"door_min_width_m", door_min_width_m},
        {"door_max_width_m", door_max_width_m},
        {"junction_min_width_m", junction_min_width_m},
        {"min_corridor_width_m", min_corridor_width_m},
        {"max_corridor_width_m", max_corridor_width_m},
        {"min_wall_support_m", min_wall_support_m},
        {"wall_window_m", wall_window_m},
        {"perpendicular_halfwidth_m", perpendicular_halfwidth_m},
        {"corridor_end_distance_m", corridor_end_distance_m},
        {"region_tolerance_beams", region_tolerance_beams},
        {"axis_alignment_tolerance_rad", axis_alignment_tolerance_rad},
        {"axis_candidate_ratio", axis_candidate_ratio}}) {
    if (absl::Status st = positive(name, v); !st.ok()) return st;
  }
  if (door_max_width_m < door_min_width_m) {
    return absl::InvalidArgumentError("options.door_max_width_m: must be >= door_min_width_m");
  }
  if (max_corridor_width_m <= min_corridor_width_m) {
    return absl::InvalidArgumentError(
        "options.max_corridor_width_m: must be > min_corridor_width_m");
  }
  if (!(d_max_m >= 0) || !std::isfinite(d_max_m)) {
    return absl::InvalidArgumentError("options.d_max_m: must be >= 0 (0 = scan.range_max_m)");
  }
  if (!(junction_margin_m >= 0) || !(door_margin_m >= 0)) {
    return absl::InvalidArgumentError("options.junction_margin_m / door_margin_m: must be >= 0");
  }
  if (axis_candidate_ratio > 1) {
    return absl::InvalidArgumentError("options.axis_candidate_ratio: must be <= 1");
  }
  return absl::OkStatus();
}

absl::StatusOr<CorridorFeatures> ExtractCorridorFeatures(const LaserScan& scan,
                                                         const CorridorFeatureOptions& o,
                                                         double axis_prior_rad) {
  if (absl::Status st = ValidateScan(scan); !st.ok()) return st;
  if (absl::Status st = o.Validate(); !st.ok()) return st;
  if (!std::isfinite(axis_prior_rad)) {
    return absl::InvalidArgumentError("axis_prior_rad: not finite");
  }
  CorridorFeatures f;
  const std::vector<Beam> beams = MakeBeams(scan);
  f.num_beams = static_cast<int>(beams.size());
  f.d_max_m = o.d_max_m > 0 ? o.d_max_m : scan.range_max_m;
  f.invalid_regions = FindInvalidRegions(beams, scan);
  f.d_left_m = f.d_right_m = f.end_ahead_m = f.end_behind_m = kInf;
  f.place = f.paper_place = PlaceClass::kOpenArea;
  std::vector<const Beam*> pts;
  for (const Beam& b : beams) {
    if (b.kind == BeamKind::kValid) pts.push_back(&b);
  }
  f.num_valid = static_cast<int>(pts.size());
  f.paper_place = PlaceClass::kUnknown;
  if (pts.size() < 10) return f;

  // Axis and walls: the candidate closest to the prior that gives two
  // parallel walls (a tracker's prior may be the corridor just left behind),
  // with two rounds of the joint direction refinement.
  std::vector<Eigen::Vector2d> q;
  const std::vector<double> candidates =
      AxisCandidates(pts, AxisRange(axis_prior_rad), o.axis_candidate_ratio);
  for (size_t k = 0; k < candidates.size() && k < 4; ++k) {
    double axis = candidates[k];
    std::vector<Eigen::Vector2d> qk = ToCorridorFrame(pts, axis);
    WallFit left = FitWallOffset(qk, pts, 1, o), right = FitWallOffset(qk, pts, -1, o);
    for (int iter = 0; iter < 2 && left.ok && right.ok; ++iter) {
      axis = AxisRange(axis +
                       RefineDirection(qk, pts, left, right, o.wall_tolerance_m, o.wall_window_m));
      qk = ToCorridorFrame(pts, axis);
      left = FitWallOffset(qk, pts, 1, o);
      right = FitWallOffset(qk, pts, -1, o);
    }
    const double width = left.offset + right.offset;
    const bool ok =
        left.ok && right.ok && width >= o.min_corridor_width_m && width <= o.max_corridor_width_m;
    if (k > 0 && !ok) continue;  // keep the first candidate's values when none works
    f.axis_rad = axis;
    f.heading_rad = -axis;
    f.wall_left_m = left.offset;
    f.wall_right_m = right.offset;
    f.wall_left_support_m = left.support;
    f.wall_right_support_m = right.support;
    f.width_m = width;
    f.has_corridor = ok;
    q = std::move(qk);
    if (ok) break;
  }
  const double axis = f.axis_rad;
  if (!f.has_corridor) return f;
  f.lateral_offset_m = 0.5 * (f.wall_right_m - f.wall_left_m);

  // Paper d_L / d_R: what the perpendicular beams see.
  std::vector<double> dl, dr;
  for (const Eigen::Vector2d& p : q) {
    if (std::abs(p.x()) > o.perpendicular_halfwidth_m) continue;
    (p.y() > 0 ? dl : dr).push_back(std::abs(p.y()));
  }
  f.d_left_m = Median(dl);
  f.d_right_m = Median(dr);

  FindOpenings(beams, axis, 1, f.wall_left_m, f.d_max_m, o, &f.openings);
  FindOpenings(beams, axis, -1, f.wall_right_m, f.d_max_m, o, &f.openings);
  f.end_ahead_m = EndDistance(q, f.wall_left_m, f.wall_right_m, 1);
  f.end_behind_m = EndDistance(q, f.wall_left_m, f.wall_right_m, -1);

  // Eqs 5–7.
  const double w_over_d = std::min(1.0, f.width_m / f.d_max_m);
  f.theta_max_rad = std::asin(w_over_d);
  f.theta_min_rad = std::asin(0.5 * w_over_d);
  const double tol = o.region_tolerance_beams * scan.angle_increment_rad;
  std::vector<const InvalidRegion*> eq6;
  for (InvalidRegion& r : f.invalid_regions) {
    const double phi = Wrap(r.center_rad - axis);
    r.ahead = std::abs(phi) <= o.axis_alignment_tolerance_rad;
    r.along_axis = r.ahead || std::abs(phi) >= M_PI - o.axis_alignment_tolerance_rad;
    r.expected_width_rad = std::asin(std::min(1.0, f.wall_left_m / f.d_max_m)) +
                           std::asin(std::min(1.0, f.wall_right_m / f.d_max_m));
    r.satisfies_eq6 = !r.truncated && r.width_rad >= f.theta_min_rad - tol &&
                      r.width_rad <= f.theta_max_rad + tol;
    if (r.satisfies_eq6) eq6.push_back(&r);
  }
  if (eq6.size() == 1) {
    f.paper_place = PlaceClass::kCorridorEnd;
  } else if (eq6.size() == 2 && std::abs(Wrap(eq6[0]->center_rad - eq6[1]->center_rad)) >=
                                    M_PI - o.axis_alignment_tolerance_rad) {
    f.paper_place = PlaceClass::kCorridorMiddle;
  }

  bool junction = false;
  for (const SideOpening& g : f.openings) {
    if (g.kind == OpeningKind::kJunction && g.begin_m - o.junction_margin_m <= 0 &&
        g.end_m + o.junction_margin_m >= 0) {
      junction = true;
    }
    if (g.kind == OpeningKind::kDoor && g.begin_m - o.door_margin_m <= 0 &&
        g.end_m + o.door_margin_m >= 0) {
      (g.side == Side::kLeft ? f.door_left : f.door_right) = true;
    }
  }
  if (junction) {
    f.place = PlaceClass::kJunction;
  } else if (f.door_left || f.door_right) {
    f.place = PlaceClass::kDoorArea;
  } else if (std::min(f.end_ahead_m, f.end_behind_m) <= o.corridor_end_distance_m) {
    f.place = PlaceClass::kCorridorEnd;
  } else {
    f.place = PlaceClass::kCorridorMiddle;
  }
  return f;
}

std::string DescribeFeatures(const CorridorFeatures& f) {
  std::string s =
      absl::StrFormat("%s (paper: %s)", PlaceClassName(f.place), PlaceClassName(f.paper_place));
  if (!f.has_corridor) return absl::StrCat(s, ", no corridor, ", f.num_valid, " returns");
  absl::StrAppendFormat(&s, ", w=%.3f offset=%+.3f heading=%+.1fdeg dL=%.3f dR=%.3f", f.width_m,
                        f.lateral_offset_m, f.heading_rad * 180 / M_PI, f.d_left_m, f.d_right_m);
  absl::StrAppendFormat(&s, " end=%.2f/%.2f regions=%d", f.end_ahead_m, f.end_behind_m,
                        static_cast<int>(f.invalid_regions.size()));
  for (const SideOpening& g : f.openings) {
    absl::StrAppendFormat(&s, " [%s %s %.2f..%.2f d=%.2f%s]", SideName(g.side),
                          OpeningKindName(g.kind), g.begin_m, g.end_m, g.depth_m,
                          g.complete ? "" : " partial");
  }
  return s;
}

}  // namespace signmap::laser
