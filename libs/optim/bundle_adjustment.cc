#include "libs/optim/bundle_adjustment.h"

#include <cmath>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/optim/optim_internal.h"

namespace signmap::optim {
namespace {

using internal::PoseParams;

// Above this many free poses the reduced camera system is solved sparsely;
// below it a dense Cholesky of the (6n x 6n) Schur complement is faster.
constexpr int kDenseSchurMaxPoses = 60;

std::string Idx(const char* name, size_t i) { return absl::StrCat(name, "[", i, "]"); }

absl::Status CheckIndex(int value, size_t size, const std::string& field) {
  if (value < 0 || static_cast<size_t>(value) >= size) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", value, " out of range [0, ", size, ")"));
  }
  return absl::OkStatus();
}

absl::Status ValidateOptions(const BaOptions& o) {
  if (o.max_iterations < 1) return absl::InvalidArgumentError("options.max_iterations: must be >= 1");
  if (o.num_threads < 1) return absl::InvalidArgumentError("options.num_threads: must be >= 1");
  if (!std::isfinite(o.huber_px)) return absl::InvalidArgumentError("options.huber_px: not finite");
  if (!(std::isfinite(o.inlier_chi2) && o.inlier_chi2 > 0.0)) {
    return absl::InvalidArgumentError("options.inlier_chi2: must be finite and > 0");
  }
  if (o.outlier_rounds < 0) return absl::InvalidArgumentError("options.outlier_rounds: must be >= 0");
  return absl::OkStatus();
}

absl::Status ValidateProblem(const BaProblem& p) {
  RETURN_IF_ERROR(internal::CheckCamera(p.camera, "camera"));
  for (size_t i = 0; i < p.poses.size(); ++i) {
    RETURN_IF_ERROR(internal::CheckPose(p.poses[i].T_cw, Idx("poses", i) + ".T_cw"));
  }
  for (size_t i = 0; i < p.points.size(); ++i) {
    RETURN_IF_ERROR(internal::CheckFinite(p.points[i].p_w, Idx("points", i) + ".p_w"));
  }
  std::vector<bool> point_observed(p.points.size(), false);
  for (size_t i = 0; i < p.observations.size(); ++i) {
    const BaObservation& o = p.observations[i];
    const std::string f = Idx("observations", i);
    RETURN_IF_ERROR(CheckIndex(o.pose, p.poses.size(), f + ".pose"));
    RETURN_IF_ERROR(CheckIndex(o.point, p.points.size(), f + ".point"));
    RETURN_IF_ERROR(internal::CheckFinite(o.uv, f + ".uv"));
    RETURN_IF_ERROR(internal::CheckSigma(o.sigma_px, f + ".sigma_px"));
    point_observed[o.point] = true;
  }
  for (size_t i = 0; i < p.pose_priors.size(); ++i) {
    const BaPosePrior& pr = p.pose_priors[i];
    const std::string f = Idx("pose_priors", i);
    RETURN_IF_ERROR(CheckIndex(pr.pose, p.poses.size(), f + ".pose"));
    RETURN_IF_ERROR(internal::CheckPose(pr.T_cw, f + ".T_cw"));
    RETURN_IF_ERROR(internal::CheckInformation(pr.information, f + ".information"));
  }
  for (size_t i = 0; i < p.relative_poses.size(); ++i) {
    const BaRelativePose& rp = p.relative_poses[i];
    const std::string f = Idx("relative_poses", i);
    RETURN_IF_ERROR(CheckIndex(rp.pose_a, p.poses.size(), f + ".pose_a"));
    RETURN_IF_ERROR(CheckIndex(rp.pose_b, p.poses.size(), f + ".pose_b"));
    if (rp.pose_a == rp.pose_b) return absl::InvalidArgumentError(f + ".pose_b: same as pose_a");
    RETURN_IF_ERROR(internal::CheckPose(rp.T_ab, f + ".T_ab"));
    RETURN_IF_ERROR(internal::CheckInformation(rp.information, f + ".information"));
  }
  bool gauge = !p.pose_priors.empty();
  for (const BaPose& pose : p.poses) gauge = gauge || pose.fixed;
  int fixed_points = 0;
  for (size_t i = 0; i < p.points.size(); ++i) fixed_points += p.points[i].fixed && point_observed[i];
  if (!gauge && fixed_points < 3 && !p.observations.empty()) {
    return absl::InvalidArgumentError(
        "poses: no pose is fixed, there is no pose prior and fewer than 3 observed points are fixed "
        "(gauge freedom); fix a pose or add a prior");
  }
  return absl::OkStatus();
}

// Prior on T_cw: [angle-axis(R * R_prior^T); t - t_prior], whitened.
struct PosePriorError {
  PosePriorError(const Eigen::Isometry3d& T_prior, const Eigen::Matrix<double, 6, 6>& information)
      : R_prior_t(T_prior.linear().transpose()), t_prior(T_prior.translation()) {
    sqrt_information = information.llt().matrixL().transpose();
  }
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    T R[9];
    ceres::AngleAxisToRotationMatrix(pose, R);  // column-major
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> Rm(R);
    const Eigen::Matrix<T, 3, 3> dR = Rm * R_prior_t.cast<T>();
    Eigen::Matrix<T, 6, 1> e;
    ceres::RotationMatrixToAngleAxis(dR.data(), e.data());
    for (int k = 0; k < 3; ++k) e[3 + k] = pose[3 + k] - T(t_prior[k]);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_information.cast<T>() * e;
    return true;
  }
  Eigen::Matrix3d R_prior_t;
  Eigen::Vector3d t_prior;
  Eigen::Matrix<double, 6, 6> sqrt_information;
};

// Relative pose: E = T_ab⁻¹ · T_cw_a · T_cw_b⁻¹ → [angle-axis(R_E); t_E],
// whitened. Parameters: pose a (6), pose b (6).
struct RelativePoseError {
  RelativePoseError(const Eigen::Isometry3d& T_ab, const Eigen::Matrix<double, 6, 6>& information)
      : R_ba(T_ab.linear().transpose()), t_ab(T_ab.translation()) {
    sqrt_information = information.llt().matrixL().transpose();
  }
  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, T* residual) const {
    T Ra[9], Rb[9];
    ceres::AngleAxisToRotationMatrix(pose_a, Ra);  // column-major
    ceres::AngleAxisToRotationMatrix(pose_b, Rb);
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> Ram(Ra), Rbm(Rb);
    const Eigen::Matrix<T, 3, 1> ta(pose_a[3], pose_a[4], pose_a[5]);
    const Eigen::Matrix<T, 3, 1> tb(pose_b[3], pose_b[4], pose_b[5]);
    // T_cw_a · T_cw_b⁻¹ = [Ra Rbᵀ, ta − Ra Rbᵀ tb]; E = [R_ba R, R_ba (t − t_ab)].
    const Eigen::Matrix<T, 3, 3> R = Ram * Rbm.transpose();
    const Eigen::Matrix<T, 3, 1> t = ta - R * tb;
    const Eigen::Matrix<T, 3, 3> RE = R_ba.cast<T>() * R;
    Eigen::Matrix<T, 6, 1> e;
    ceres::RotationMatrixToAngleAxis(RE.data(), e.data());
    e.template tail<3>() = R_ba.cast<T>() * (t - t_ab.cast<T>());
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_information.cast<T>() * e;
    return true;
  }
  Eigen::Matrix3d R_ba;
  Eigen::Vector3d t_ab;
  Eigen::Matrix<double, 6, 6> sqrt_information;
};

struct Chi2 {
  bool in_front = false;
  double error_px2 = 0;  // |e|^2 [px^2]
  double chi2 = 0;       // |e|^2 / sigma^2
};

Chi2 Evaluate(const BaProblem& p, const BaObservation& o, const std::vector<PoseParams>& poses,
              const std::vector<Eigen::Vector3d>& points) {
  Chi2 c;
  Eigen::Vector2d e;
  c.in_front = internal::PixelError(p.camera, internal::FromParams(poses[o.pose]), points[o.point], o.uv, &e);
  if (c.in_front) {
    c.error_px2 = e.squaredNorm();
    c.chi2 = c.error_px2 / (o.sigma_px * o.sigma_px);
  }
  return c;
}

}  // namespace

absl::StatusOr<BaSummary> BundleAdjust(BaProblem& problem, const BaOptions& options) {
  RETURN_IF_ERROR(ValidateOptions(options));
  RETURN_IF_ERROR(ValidateProblem(problem));

  std::vector<PoseParams> poses(problem.poses.size());
  for (size_t i = 0; i < poses.size(); ++i) poses[i] = internal::ToParams(problem.poses[i].T_cw);
  std::vector<Eigen::Vector3d> points(problem.points.size());
  for (size_t i = 0; i < points.size(); ++i) points[i] = problem.points[i].p_w;

  const size_t n_obs = problem.observations.size();
  std::vector<Chi2> initial(n_obs);
  std::vector<bool> active(n_obs);
  for (size_t i = 0; i < n_obs; ++i) {
    initial[i] = Evaluate(problem, problem.observations[i], poses, points);
    active[i] = initial[i].in_front;
  }

  BaSummary summary;
  std::unique_ptr<ceres::LossFunction> huber;
  if (options.huber_px > 0.0) huber = std::make_unique<ceres::HuberLoss>(options.huber_px);

  for (int round = 0; round <= options.outlier_rounds; ++round) {
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem ceres_problem(problem_options);
    auto* ordering = new ceres::ParameterBlockOrdering;  // owned by the solver options
    std::vector<bool> pose_used(poses.size(), false), point_used(points.size(), false);
    // ORB-SLAM drops the robust kernel once the outliers are out.
    ceres::LossFunction* loss = round == 0 ? huber.get() : nullptr;
    int residuals = 0;
    for (size_t i = 0; i < n_obs; ++i) {
      if (!active[i]) continue;
      const BaObservation& o = problem.observations[i];
      ceres_problem.AddResidualBlock(internal::ReprojectionError::Create(problem.camera, o.uv, o.sigma_px),
                                     loss, poses[o.pose].data(), points[o.point].data());
      pose_used[o.pose] = point_used[o.point] = true;
      ++residuals;
    }
    if (residuals == 0) break;
    for (const BaPosePrior& pr : problem.pose_priors) {
      if (!pose_used[pr.pose]) continue;  // a prior alone would just copy the prior
      ceres_problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PosePriorError, 6, 6>(new PosePriorError(pr.T_cw, pr.information)),
          nullptr, poses[pr.pose].data());
    }
    // Relative poses: a pose seen by no observation enters only when it is
    // fixed (it then anchors the other one).
    for (const BaRelativePose& rp : problem.relative_poses) {
      const bool a_ok = pose_used[rp.pose_a] || problem.poses[rp.pose_a].fixed;
      const bool b_ok = pose_used[rp.pose_b] || problem.poses[rp.pose_b].fixed;
      if (!a_ok || !b_ok || (!pose_used[rp.pose_a] && !pose_used[rp.pose_b])) continue;
      ceres_problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RelativePoseError, 6, 6, 6>(
              new RelativePoseError(rp.T_ab, rp.information)),
          nullptr, poses[rp.pose_a].data(), poses[rp.pose_b].data());
      pose_used[rp.pose_a] = pose_used[rp.pose_b] = true;
    }
    int free_poses = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
      if (!pose_used[i]) continue;
      if (problem.poses[i].fixed) {
        ceres_problem.SetParameterBlockConstant(poses[i].data());
      } else {
        ++free_poses;
      }
      ordering->AddElementToGroup(poses[i].data(), 1);
    }
    int free_points = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      if (!point_used[i]) continue;
      if (problem.points[i].fixed) {
        ceres_problem.SetParameterBlockConstant(points[i].data());
      } else {
        ++free_points;
      }
      ordering->AddElementToGroup(points[i].data(), 0);
    }

    ceres::Solver::Options solver_options;
    if (free_points == 0 || free_poses == 0) {
      // Nothing to eliminate: a plain sparse normal-equation solve.
      delete ordering;
      solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    } else {
      solver_options.linear_solver_ordering.reset(ordering);
      solver_options.linear_solver_type =
          free_poses <= kDenseSchurMaxPoses ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
    }
    solver_options.sparse_linear_algebra_library_type = internal::SparseLibrary();
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.num_threads = options.num_threads;
    solver_options.logging_type = ceres::SILENT;
    solver_options.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver_options, &ceres_problem, &ceres_summary);
    if (ceres_summary.termination_type == ceres::FAILURE) {
      return absl::InternalError(absl::StrCat("ceres: ", ceres_summary.message));
    }
    summary.iterations += ceres_summary.num_successful_steps + ceres_summary.num_unsuccessful_steps;
    if (round == 0) summary.initial_cost = ceres_summary.initial_cost;
    summary.final_cost = ceres_summary.final_cost;

    if (round < options.outlier_rounds) {
      // Re-classify what the first solve used; observations that started
      // behind the camera stay out.
      for (size_t i = 0; i < n_obs; ++i) {
        if (!active[i]) continue;
        const Chi2 c = Evaluate(problem, problem.observations[i], poses, points);
        active[i] = c.in_front && c.chi2 <= options.inlier_chi2;
      }
    }
  }

  for (size_t i = 0; i < poses.size(); ++i) {
    if (!problem.poses[i].fixed) problem.poses[i].T_cw = internal::FromParams(poses[i]);
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!problem.points[i].fixed) problem.points[i].p_w = points[i];
  }

  summary.inlier.assign(n_obs, false);
  double sum_initial = 0, sum_final = 0;
  for (size_t i = 0; i < n_obs; ++i) {
    const Chi2 c = Evaluate(problem, problem.observations[i], poses, points);
    if (!initial[i].in_front || !c.in_front || c.chi2 > options.inlier_chi2) continue;
    summary.inlier[i] = true;
    ++summary.num_inliers;
    sum_initial += initial[i].error_px2;
    sum_final += c.error_px2;
  }
  if (summary.num_inliers > 0) {
    summary.initial_rmse_px = std::sqrt(sum_initial / summary.num_inliers);
    summary.final_rmse_px = std::sqrt(sum_final / summary.num_inliers);
  }
  return summary;
}

}  // namespace signmap::optim
