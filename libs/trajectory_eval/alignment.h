// Alignment of an estimated trajectory to a reference (evo's -a / -s / -as /
// --align_origin / --n_to_align), applied before the absolute pose error.
//
// The alignment is a similarity S = (s, R, t) mapping estimate-world points
// into the reference world: p_ref ≈ s·R·p_est + t. It is applied to every
// estimated pose as evo does: T' = [R·R_est | s·R·t_est + t] — rotations are
// rotated, only translations are scaled.
//
// Modes:
//  * kNone:      S = identity.
//  * kSe3:       Umeyama (Horn) least squares over the paired positions,
//                s = 1 (evo -a). For stereo, RGB-D, or monocular SLAM with
//                metric scale from odometry.
//  * kSim3:      Umeyama with scale (evo -a -s / -as), for monocular SLAM.
//  * kScaleOnly: only the Umeyama scale, R = I, t = 0 (evo -s without -a).
//  * kOrigin:    the rigid transform moving the first estimated pose onto the
//                first reference pose, T_ref0·T_est0⁻¹ (evo --align_origin).
// The Umeyama modes use `num_poses` first pairs (evo --n_to_align) or all.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/trajectory_eval/trajectory.h"

namespace signmap::trajectory_eval {

enum class AlignmentMode { kNone, kSe3, kSim3, kScaleOnly, kOrigin };

// "none" / "se3" / "sim3" / "scale" / "origin" → mode; INVALID_ARGUMENT otherwise.
absl::StatusOr<AlignmentMode> ParseAlignmentMode(const std::string& name);

struct AlignmentOptions {
  AlignmentMode mode = AlignmentMode::kNone;
  // Number of leading pairs used by the Umeyama modes; -1 (default) uses all.
  // Aligning on the first poses only shows the drift away from the start.
  int num_poses = -1;

  // INVALID_ARGUMENT when num_poses is 0 or below -1.
  absl::Status Validate() const;
};

// p_ref = scale · rotation · p_est + translation.
struct Similarity3 {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  // T' = [R·R_est | s·R·t_est + t] (see the file comment).
  Eigen::Isometry3d Apply(const Eigen::Isometry3d& T_est) const;
  // As a 4x4 matrix [sR | t; 0 1].
  Eigen::Matrix4d matrix() const;
};

// Umeyama's least-squares similarity (Eigen::umeyama) taking `src` to `dst`
// (3xN, column i ↔ column i); with_scale = false fixes s = 1. Errors:
// INVALID_ARGUMENT for different sizes or fewer than 2 points,
// FAILED_PRECONDITION for a degenerate configuration (all points on one
// point, or covariance of rank < 2 as evo checks).
absl::StatusOr<Similarity3> UmeyamaAlignment(const Eigen::Matrix3Xd& src,
                                             const Eigen::Matrix3Xd& dst, bool with_scale);

// The alignment of `est` to `ref`, which must already be associated (entry i
// ↔ entry i, same size; INVALID_ARGUMENT otherwise).
absl::StatusOr<Similarity3> ComputeAlignment(const Trajectory& ref, const Trajectory& est,
                                             const AlignmentOptions& options);

// `est` with `alignment` applied to every pose (stamps unchanged).
Trajectory ApplyAlignment(const Similarity3& alignment, const Trajectory& est);

// evo's result-title suffix for a mode: "(with SE(3) Umeyama alignment)",
// "(with Sim(3) Umeyama alignment)", "(scale corrected)",
// "(with origin alignment)", "(not aligned)"; followed by
// " (aligned poses: N)" when num_poses != -1 for the Umeyama modes.
std::string AlignmentTitle(const AlignmentOptions& options);

}  // namespace signmap::trajectory_eval
