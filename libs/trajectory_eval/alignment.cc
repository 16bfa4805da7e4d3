#include "libs/trajectory_eval/alignment.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"

namespace signmap::trajectory_eval {

absl::StatusOr<AlignmentMode> ParseAlignmentMode(const std::string& name) {
  if (name == "none") return AlignmentMode::kNone;
  if (name == "se3") return AlignmentMode::kSe3;
  if (name == "sim3") return AlignmentMode::kSim3;
  if (name == "scale") return AlignmentMode::kScaleOnly;
  if (name == "origin") return AlignmentMode::kOrigin;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown alignment '", name, "' (expected none, se3, sim3, scale or origin)"));
}

absl::Status AlignmentOptions::Validate() const {
  if (num_poses == 0 || num_poses < -1) {
    return absl::InvalidArgumentError(
        absl::StrCat("num_poses must be -1 (all) or positive, got ", num_poses));
  }
  return absl::OkStatus();
}

Eigen::Isometry3d Similarity3::Apply(const Eigen::Isometry3d& T_est) const {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rotation * T_est.linear();
  out.translation() = rotation * (scale * T_est.translation()) + translation;
  return out;
}

Eigen::Matrix4d Similarity3::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

absl::StatusOr<Similarity3> UmeyamaAlignment(const Eigen::Matrix3Xd& src,
                                             const Eigen::Matrix3Xd& dst, bool with_scale) {
  if (src.cols() != dst.cols()) {
    return absl::InvalidArgumentError(
        absl::StrCat("Umeyama alignment needs paired points: ", src.cols(), " vs ", dst.cols()));
  }
  if (src.cols() < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("Umeyama alignment needs at least 2 points, got ", src.cols()));
  }
  // evo rejects a covariance of rank < m - 1 (the rotation is then not
  // unique); Eigen::umeyama would silently return an arbitrary one.
  const Eigen::Matrix3Xd src_c = src.colwise() - src.rowwise().mean();
  const Eigen::Matrix3Xd dst_c = dst.colwise() - dst.rowwise().mean();
  const Eigen::Matrix3d cov = dst_c * src_c.transpose() / static_cast<double>(src.cols());
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(cov).singularValues();
  const double src_var = src_c.squaredNorm() / static_cast<double>(src.cols());
  if (!(src_var > 0) || !(sv(1) > 1e-12 * std::max(sv(0), 1e-300))) {
    return absl::FailedPreconditionError(
        "degenerate point configuration (covariance rank < 2): Umeyama alignment is not "
        "possible");
  }
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, with_scale);
  Similarity3 out;
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  // Eigen returns c·R; the columns of R have unit norm.
  out.scale = with_scale ? sR.col(0).norm() : 1.0;
  out.rotation = sR / out.scale;
  out.translation = T.topRightCorner<3, 1>();
  return out;
}

absl::StatusOr<Similarity3> ComputeAlignment(const Trajectory& ref, const Trajectory& est,
                                             const AlignmentOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  if (ref.size() != est.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "alignment needs associated trajectories: ", ref.size(), " vs ", est.size(), " poses"));
  }
  switch (options.mode) {
    case AlignmentMode::kNone:
      return Similarity3{};
    case AlignmentMode::kOrigin: {
      if (ref.empty()) return absl::InvalidArgumentError("origin alignment of empty trajectories");
      // evo: traj_origin @ se3_inverse(self_origin), an SE(3) (the 3x3 part is
      // R_ref0 · R_est0^T, a rotation up to the files' rounding).
      const Eigen::Isometry3d T = ref.poses[0] * est.poses[0].inverse();
      Similarity3 out;
      out.rotation = T.linear();
      out.translation = T.translation();
      return out;
    }
    case AlignmentMode::kSe3:
    case AlignmentMode::kSim3:
    case AlignmentMode::kScaleOnly: {
      const size_t n = options.num_poses == -1
                           ? ref.size()
                           : std::min(ref.size(), static_cast<size_t>(options.num_poses));
      Eigen::Matrix3Xd src(3, n), dst(3, n);
      for (size_t i = 0; i < n; ++i) {
        src.col(i) = est.position(i);
        dst.col(i) = ref.position(i);
      }
      ASSIGN_OR_RETURN(Similarity3 s,
                       UmeyamaAlignment(src, dst, options.mode != AlignmentMode::kSe3));
      if (options.mode == AlignmentMode::kScaleOnly) {
        s.rotation.setIdentity();
        s.translation.setZero();
      }
      return s;
    }
  }
  return absl::InvalidArgumentError("unknown alignment mode");
}

Trajectory ApplyAlignment(const Similarity3& alignment, const Trajectory& est) {
  Trajectory out;
  out.stamps_s = est.stamps_s;
  out.poses.reserve(est.size());
  for (const Eigen::Isometry3d& T : est.poses) out.poses.push_back(alignment.Apply(T));
  return out;
}

std::string AlignmentTitle(const AlignmentOptions& options) {
  std::string title;
  bool umeyama = true;
  switch (options.mode) {
    case AlignmentMode::kSe3:
      title = "(with SE(3) Umeyama alignment)";
      break;
    case AlignmentMode::kSim3:
      title = "(with Sim(3) Umeyama alignment)";
      break;
    case AlignmentMode::kScaleOnly:
      title = "(scale corrected)";
      break;
    case AlignmentMode::kOrigin:
      title = "(with origin alignment)";
      umeyama = false;
      break;
    case AlignmentMode::kNone:
      title = "(not aligned)";
      umeyama = false;
      break;
  }
  if (umeyama && options.num_poses != -1) {
    absl::StrAppend(&title, " (aligned poses: ", options.num_poses, ")");
  }
  return title;
}

}  // namespace signmap::trajectory_eval
