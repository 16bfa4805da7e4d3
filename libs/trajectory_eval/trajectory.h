// The trajectory type of signmap::trajectory_eval and its readers.
//
// A Trajectory is a list of poses T_world_sensor, with a timestamp per pose
// (TUM, EuRoC) or without (KITTI: a "path" in evo's words). It mirrors evo's
// PoseTrajectory3D / PosePath3D closely enough that every metric computed on
// it agrees with evo to rounding:
//  * poses are kept as read: a KITTI rotation that is orthonormal only to the
//    file's 6-7 digits is NOT re-orthonormalised (evo multiplies the raw 4x4
//    matrices and inverts them as [R^T | -R^T t]; Eigen::Isometry3d does the
//    same, so `poses[i].inverse()` is evo's `se3_inverse`);
//  * TUM and EuRoC quaternions are normalised when converted to a rotation
//    matrix (as evo's `quaternion_matrix` does).
//
// Formats (evo's sub-command names):
//  * kTum:   "stamp tx ty tz qx qy qz qw" per line (libs/datasets/trajectory_io.h).
//  * kKitti: 12 numbers of the row-major 3x4 [R | t] per line, no stamps.
//  * kEuroc: the EuRoC ground-truth CSV (state_groundtruth_estimate0/data.csv,
//            "#timestamp [ns], p_RS_R_x, p_RS_R_y, p_RS_R_z, q_RS_w, q_RS_x,
//            q_RS_y, q_RS_z, ..." — at least 8 comma-separated columns, '#'
//            comment lines). Stamps are converted like evo: the nanosecond
//            integer is parsed as a double and divided by 1e9 (this rounds
//            to ~0.2 us at 2014 epoch times; association tolerances are ms).
//
// All functions are thread-compatible; errors are absl::Status values.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/datasets/trajectory_io.h"

namespace signmap::trajectory_eval {

// A sequence of poses T_world_sensor (translation in [m]), optionally stamped.
struct Trajectory {
  // Either empty (no time information, e.g. KITTI) or one stamp [s] per pose.
  std::vector<double> stamps_s;
  // T_world_sensor per entry. The linear part is a rotation up to the input
  // file's rounding; a Sim(3) alignment scales translations only (evo's
  // convention), so it stays a rotation after alignment too.
  std::vector<Eigen::Isometry3d> poses;

  size_t size() const { return poses.size(); }
  bool empty() const { return poses.empty(); }
  bool has_stamps() const { return !stamps_s.empty(); }
  // Translation of pose i [m].
  Eigen::Vector3d position(size_t i) const { return poses[i].translation(); }
  // The entries with the given indices, in that order (repeats allowed, like
  // evo's reduce_to_ids). Indices must be < size().
  Trajectory Subset(const std::vector<size_t>& indices) const;
  // OK when stamps are empty or one per pose and every value is finite.
  absl::Status Validate() const;
};

// File formats understood by ReadTrajectory (named as evo's sub-commands).
enum class TrajectoryFormat { kTum, kKitti, kEuroc };

// "tum" / "kitti" / "euroc" → format; INVALID_ARGUMENT otherwise.
absl::StatusOr<TrajectoryFormat> ParseTrajectoryFormat(const std::string& name);

// Conversions from the readers of libs/datasets.
Trajectory FromTum(const std::vector<datasets::StampedPose3D>& poses);
// `stamps_s` may be empty (a path) or hold one stamp per pose (KITTI times.txt).
Trajectory FromKitti(const std::vector<datasets::KittiPose>& poses,
                     const std::vector<double>& stamps_s = {});

// Reads the EuRoC ground-truth CSV described above. Errors: NOT_FOUND, or
// INVALID_ARGUMENT "<file>:<line>: <field>: ..." for fewer than 8 columns, a
// non-finite number or a zero quaternion. Rows are kept in file order.
absl::StatusOr<Trajectory> ReadEurocCsv(const std::string& path);
absl::StatusOr<Trajectory> ParseEurocCsv(const std::string& content, const std::string& name);

// Reads a file in `format`. For kEuroc this is the ground-truth CSV; an
// estimate for a EuRoC sequence is usually a TUM file (evo_ape euroc
// data.csv est.tum), so callers pick the format per file.
absl::StatusOr<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format);

// Reads one stamp [s] per non-blank line (KITTI times.txt).
absl::StatusOr<std::vector<double>> ReadStamps(const std::string& path);

}  // namespace signmap::trajectory_eval
