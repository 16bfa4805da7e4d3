#include "libs/trajectory_eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"

namespace signmap::trajectory_eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Rotation angle of a (near-)rotation matrix in [0, pi], robust for small
// angles (atan2 of the quaternion, not acos of the trace).
double RotationAngleRad(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

double PoseError(const Eigen::Isometry3d& E, PoseRelation relation) {
  switch (relation) {
    case PoseRelation::kTranslation:
      return E.translation().norm();
    case PoseRelation::kRotationAngleDeg:
      return RotationAngleRad(E.linear()) * 180.0 / kPi;
    case PoseRelation::kRotationAngleRad:
      return RotationAngleRad(E.linear());
    case PoseRelation::kRotationPart:
      return (E.linear() - Eigen::Matrix3d::Identity()).norm();
    case PoseRelation::kFull:
      return (E.matrix() - Eigen::Matrix4d::Identity()).norm();
  }
  return 0.0;
}

// Python's str() of a float for the titles: "10.0", "0.5", "1e-05" is not
// needed for sane deltas, so %.12g plus ".0" for integral values.
std::string PythonFloat(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.12g", v);
  std::string s(buf);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::vector<std::pair<size_t, size_t>> ConsecutiveIdPairs(const std::vector<size_t>& ids) {
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t k = 0; k + 1 < ids.size(); ++k) pairs.emplace_back(ids[k], ids[k + 1]);
  return pairs;
}

}  // namespace

absl::StatusOr<PoseRelation> ParsePoseRelation(const std::string& name) {
  if (name == "trans_part" || name == "translation") return PoseRelation::kTranslation;
  if (name == "angle_deg") return PoseRelation::kRotationAngleDeg;
  if (name == "angle_rad") return PoseRelation::kRotationAngleRad;
  if (name == "rot_part") return PoseRelation::kRotationPart;
  if (name == "full") return PoseRelation::kFull;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown pose relation '", name,
                   "' (expected trans_part, angle_deg, angle_rad, rot_part or full)"));
}

std::string PoseRelationTitle(PoseRelation relation) {
  switch (relation) {
    case PoseRelation::kTranslation:
      return "translation part (m)";
    case PoseRelation::kRotationAngleDeg:
      return "rotation angle in degrees (deg)";
    case PoseRelation::kRotationAngleRad:
      return "rotation angle in radians (rad)";
    case PoseRelation::kRotationPart:
      return "rotation part (unit-less)";
    case PoseRelation::kFull:
      return "full transformation (unit-less)";
  }
  return "";
}

absl::StatusOr<Statistics> ComputeStatistics(const std::vector<double>& errors) {
  if (errors.empty()) return absl::InvalidArgumentError("no errors to summarise");
  Statistics s;
  s.count = errors.size();
  const double n = static_cast<double>(errors.size());
  double sum = 0, sse = 0;
  s.min = s.max = errors.front();
  for (double e : errors) {
    if (!std::isfinite(e)) return absl::InvalidArgumentError("non-finite error value");
    sum += e;
    sse += e * e;
    s.min = std::min(s.min, e);
    s.max = std::max(s.max, e);
  }
  s.mean = sum / n;
  s.sse = sse;
  s.rmse = std::sqrt(sse / n);
  double var = 0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted(errors);
  const size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + mid, sorted.end());
  s.median = sorted[mid];
  if (sorted.size() % 2 == 0) {
    const double lower = *std::max_element(sorted.begin(), sorted.begin() + mid);
    s.median = (lower + s.median) / 2.0;
  }
  return s;
}

std::string FormatStatistics(const std::string& title, const Statistics& stats) {
  const std::pair<const char*, double> rows[] = {
      {"max", stats.max},   {"mean", stats.mean}, {"median", stats.median}, {"min", stats.min},
      {"rmse", stats.rmse}, {"sse", stats.sse},   {"std", stats.std}};
  std::string out = title + "\n\n";
  char line[128];
  for (const auto& [name, value] : rows) {
    std::snprintf(line, sizeof(line), "%10s\t%.6f\n", name, value);
    out += line;
  }
  return out;
}

absl::StatusOr<ApeResult> ComputeApe(const Trajectory& ref, const Trajectory& est,
                                     const ApeOptions& options) {
  ApeResult result;
  ASSIGN_OR_RETURN(result.synced, Associate(ref, est, options.association));
  ASSIGN_OR_RETURN(result.alignment,
                   ComputeAlignment(result.synced.ref, result.synced.est, options.alignment));
  result.synced.est = ApplyAlignment(result.alignment, result.synced.est);
  const Trajectory& q = result.synced.ref;
  const Trajectory& p = result.synced.est;
  result.errors.reserve(q.size());
  for (size_t i = 0; i < q.size(); ++i) {
    if (options.relation == PoseRelation::kTranslation) {
      // evo: positions_est - positions_ref, no SE(3) product.
      result.errors.push_back((p.position(i) - q.position(i)).norm());
    } else {
      result.errors.push_back(PoseError(q.poses[i].inverse() * p.poses[i], options.relation));
    }
  }
  ASSIGN_OR_RETURN(result.stats, ComputeStatistics(result.errors));
  result.title = absl::StrCat("APE w.r.t. ", PoseRelationTitle(options.relation), "\n",
                              AlignmentTitle(options.alignment));
  return result;
}

absl::Status RpeOptions::Validate() const {
  if (!std::isfinite(delta) || delta <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("delta must be positive, got ", delta));
  }
  if (delta_unit == DeltaUnit::kFrames && delta != std::floor(delta)) {
    return absl::InvalidArgumentError(
        absl::StrCat("delta must be an integer number of frames, got ", delta));
  }
  if (!std::isfinite(rel_delta_tol) || rel_delta_tol < 0) {
    return absl::InvalidArgumentError("rel_delta_tol must be >= 0");
  }
  RETURN_IF_ERROR(association.Validate());
  return alignment.Validate();
}

absl::StatusOr<std::vector<std::pair<size_t, size_t>>> RpePairs(const Trajectory& poses,
                                                                const RpeOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  const size_t n = poses.size();
  std::vector<std::pair<size_t, size_t>> pairs;
  if (options.delta_unit == DeltaUnit::kFrames) {
    const size_t d = static_cast<size_t>(options.delta);
    if (options.all_pairs) {
      for (size_t i = 0; i + d < n; ++i) pairs.emplace_back(i, i + d);
    } else {
      std::vector<size_t> ids;
      for (size_t i = 0; i < n; i += d) ids.push_back(i);
      pairs = ConsecutiveIdPairs(ids);
    }
  } else if (options.all_pairs) {
    // Accumulated path length, then per i the closest path length to delta.
    std::vector<double> dist(n, 0.0);
    for (size_t i = 1; i < n; ++i) {
      dist[i] = dist[i - 1] + (poses.position(i) - poses.position(i - 1)).norm();
    }
    const double tol = options.delta * options.rel_delta_tol;
    for (size_t i = 0; i + 1 < n; ++i) {
      size_t best = i + 1;
      double best_res = std::abs(dist[i + 1] - dist[i] - options.delta);
      for (size_t j = i + 2; j < n; ++j) {
        const double res = std::abs(dist[j] - dist[i] - options.delta);
        if (res < best_res) {
          best_res = res;
          best = j;
        }
        // Path length only grows: once past delta + best residual, stop.
        if (dist[j] - dist[i] - options.delta > best_res) break;
      }
      if (best_res <= tol) pairs.emplace_back(i, best);
    }
  } else {
    std::vector<size_t> ids;
    double path = 0.0;
    for (size_t i = 1; i < n; ++i) {
      path += (poses.position(i) - poses.position(i - 1)).norm();
      if (path >= options.delta) {
        ids.push_back(i);
        path = 0.0;
      }
    }
    pairs = ConsecutiveIdPairs(ids);
  }
  if (pairs.empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "delta = ", options.delta, options.delta_unit == DeltaUnit::kFrames ? " (frames)" : " (m)",
        " produced an empty index list among ", n, " poses - try a lower value"));
  }
  return pairs;
}

absl::StatusOr<RpeResult> ComputeRpe(const Trajectory& ref, const Trajectory& est,
                                     const RpeOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  RpeResult result;
  ASSIGN_OR_RETURN(result.synced, Associate(ref, est, options.association));
  ASSIGN_OR_RETURN(result.alignment,
                   ComputeAlignment(result.synced.ref, result.synced.est, options.alignment));
  result.synced.est = ApplyAlignment(result.alignment, result.synced.est);
  const Trajectory& q = result.synced.ref;
  const Trajectory& p = result.synced.est;
  ASSIGN_OR_RETURN(result.id_pairs, RpePairs(options.pairs_from_reference ? q : p, options));
  result.errors.reserve(result.id_pairs.size());
  for (const auto& [i, j] : result.id_pairs) {
    const Eigen::Isometry3d q_rel = q.poses[i].inverse() * q.poses[j];
    const Eigen::Isometry3d p_rel = p.poses[i].inverse() * p.poses[j];
    result.errors.push_back(PoseError(q_rel.inverse() * p_rel, options.relation));
  }
  ASSIGN_OR_RETURN(result.stats, ComputeStatistics(result.errors));
  const std::string delta_text =
      options.delta_unit == DeltaUnit::kFrames
          ? absl::StrCat(static_cast<long long>(options.delta), " (frames)")
          : absl::StrCat(PythonFloat(options.delta), " (m)");
  result.title =
      absl::StrCat("RPE w.r.t. ", PoseRelationTitle(options.relation), "\nfor delta = ", delta_text,
                   options.all_pairs ? " using all pairs" : " using consecutive pairs", "\n",
                   AlignmentTitle(options.alignment));
  return result;
}

}  // namespace signmap::trajectory_eval
