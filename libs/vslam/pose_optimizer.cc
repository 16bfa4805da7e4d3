#include "libs/vslam/pose_optimizer.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace signmap::vslam {
namespace {

// Robust cost, gradient system of the active set at T.
// The prior's residual at T: [angle-axis(R_E); t_E], E = T_prior · T⁻¹. With
// the left update T ← exp(d) · T used here, E ← E · exp(d)⁻¹ and, for E near
// the identity, the residual moves by −d (Jacobian −I).
Eigen::Matrix<double, 6, 1> PriorResidual(const PosePrior& prior, const Eigen::Isometry3d& T) {
  const Eigen::Isometry3d E = prior.T_cw * T.inverse();
  const Eigen::AngleAxisd aa(E.linear());
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = aa.angle() * aa.axis();
  r.tail<3>() = E.translation();
  return r;
}

double BuildSystem(const PinholeCamera& cam, const std::vector<PoseObservation>& obs,
                   const std::vector<bool>& active, const Eigen::Isometry3d& T, bool robust,
                   double huber_delta, const PosePrior* prior, Eigen::Matrix<double, 6, 6>* H,
                   Eigen::Matrix<double, 6, 1>* g) {
  H->setZero();
  g->setZero();
  double cost = 0;
  if (prior != nullptr) {
    const Eigen::Matrix<double, 6, 1> r = PriorResidual(*prior, T);
    cost += r.dot(prior->information * r);
    *H += prior->information;
    *g -= prior->information * r;
  }
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!active[i]) continue;
    const Eigen::Vector3d pc = T * obs[i].p_w;
    if (pc.z() <= 1e-6) {
      cost += huber_delta * huber_delta;
      continue;
    }
    const double iz = 1.0 / pc.z();
    const Eigen::Vector2d e = cam.Project(pc) - obs[i].uv;
    const double chi2 = e.squaredNorm() * obs[i].inv_sigma2;
    double w = obs[i].inv_sigma2;
    if (robust) {
      const double r = std::sqrt(chi2);
      if (r > huber_delta) {
        w *= huber_delta / r;
        cost += 2 * huber_delta * r - huber_delta * huber_delta;
      } else {
        cost += chi2;
      }
    } else {
      cost += chi2;
    }
    Eigen::Matrix<double, 2, 3> Jp;
    Jp << cam.fx() * iz, 0, -cam.fx() * pc.x() * iz * iz, 0, cam.fy() * iz,
        -cam.fy() * pc.y() * iz * iz;
    Eigen::Matrix<double, 3, 6> Jt;
    Jt.leftCols<3>() << 0, pc.z(), -pc.y(), -pc.z(), 0, pc.x(), pc.y(), -pc.x(), 0;  // -[pc]x
    Jt.rightCols<3>().setIdentity();
    const Eigen::Matrix<double, 2, 6> J = Jp * Jt;
    *H += w * J.transpose() * J;
    *g += w * J.transpose() * e;
  }
  return cost;
}

Eigen::Isometry3d Retract(const Eigen::Matrix<double, 6, 1>& d, const Eigen::Isometry3d& T) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = d.head<3>();
  if (w.norm() > 1e-12) D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  D.translation() = d.tail<3>();
  return D * T;
}

}  // namespace

PoseRefineResult RefinePose(const PinholeCamera& cam, const std::vector<PoseObservation>& obs,
                            Eigen::Isometry3d* T_cw, const PoseRefineOptions& o,
                            const PosePrior* prior) {
  PoseRefineResult res;
  res.inlier.assign(obs.size(), true);
  if (obs.empty()) return res;
  const double delta = std::sqrt(o.chi2_threshold);
  Eigen::Isometry3d T = *T_cw;
  for (int round = 0; round < o.rounds; ++round) {
    const bool robust = round < o.rounds - 1;
    double lambda = 1e-3;
    Eigen::Matrix<double, 6, 6> H;
    Eigen::Matrix<double, 6, 1> g;
    double cost = BuildSystem(cam, obs, res.inlier, T, robust, delta, prior, &H, &g);
    for (int it = 0; it < o.iterations_per_round; ++it) {
      Eigen::Matrix<double, 6, 6> A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-9);
      const Eigen::Matrix<double, 6, 1> step = -A.ldlt().solve(g);
      if (!step.allFinite()) break;
      const Eigen::Isometry3d T_new = Retract(step, T);
      Eigen::Matrix<double, 6, 6> H_new;
      Eigen::Matrix<double, 6, 1> g_new;
      const double cost_new = BuildSystem(cam, obs, res.inlier, T_new, robust, delta, prior, &H_new, &g_new);
      if (cost_new < cost) {
        T = T_new;
        H = H_new;
        g = g_new;
        const bool converged = cost - cost_new < 1e-6 * cost;
        cost = cost_new;
        lambda = std::max(1e-7, lambda * 0.3);
        if (converged || step.norm() < 1e-8) break;
      } else {
        lambda *= 10;
        if (lambda > 1e6) break;
      }
    }
    // Reclassify every observation (outliers may return).
    for (size_t i = 0; i < obs.size(); ++i) {
      const Eigen::Vector3d pc = T * obs[i].p_w;
      res.inlier[i] = pc.z() > 1e-6 &&
                      (cam.Project(pc) - obs[i].uv).squaredNorm() * obs[i].inv_sigma2 <=
                          o.chi2_threshold;
    }
  }
  double sse = 0;
  res.inliers = 0;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!res.inlier[i]) continue;
    ++res.inliers;
    sse += (cam.Project(T * obs[i].p_w) - obs[i].uv).squaredNorm();
  }
  res.rmse_px = res.inliers > 0 ? std::sqrt(sse / res.inliers) : 0.0;
  *T_cw = T;
  return res;
}

}  // namespace signmap::vslam
