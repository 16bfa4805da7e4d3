// Trajectory files used by the evaluations (ATE / RPE against evo's numbers):
//
//  * TUM format (TUM RGB-D benchmark, evo `--tum`): one pose per line,
//    "timestamp tx ty tz qx qy qz qw", '#' starts a comment line, blank lines
//    are skipped. Pose = T_world_sensor: position of the sensor [m] and its
//    orientation in the trajectory's world frame (for TUM RGB-D ground truth:
//    the camera optical centre in the motion-capture frame).
//  * KITTI odometry format: one pose per line, the 12 numbers of the 3x4
//    row-major matrix [R | t] = T_world_camera (camera 0 in the frame of the
//    first camera pose), no timestamps (they live in a separate times.txt).
//
// Readers accept any whitespace between fields and CRLF line ends and fail on
// the first malformed line with INVALID_ARGUMENT "<file>:<line>: <field>: ...".
// Writers emit the shortest text that reads back to the same doubles.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::datasets {

// One TUM trajectory entry: T_world_sensor at `stamp_s`.
struct StampedPose3D {
  double stamp_s = 0.0;                                             // [s], as in the file
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();             // tx ty tz [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit, Hamilton

  Eigen::Isometry3d T_world_sensor() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = orientation.toRotationMatrix();
    T.translation() = position_m;
    return T;
  }
};

struct TumTrajectoryReadOptions {
  // Quaternions whose norm differs from 1 by more than this are rejected; the
  // rest are normalised. TUM files print 4 decimals (|q| - 1 ~ 1e-4), so 1e-2
  // accepts all published files while catching swapped or missing columns.
  double quaternion_norm_tolerance = 1e-2;
  // Timestamps must not decrease. Equal stamps are accepted because published
  // files contain them (TUM fr2_desk ground truth line 10863, EuRoC V1_02
  // estimate: 4 times); evo accepts them too. False accepts any order (the
  // entries are returned in file order).
  bool require_sorted_stamps = true;
};

// Reads a TUM trajectory. An empty file (or comments only) gives an empty
// vector. Errors: NOT_FOUND for a missing file; INVALID_ARGUMENT naming file,
// line and field for a wrong column count, a non-finite value, a zero or
// non-unit quaternion, or a decreasing timestamp.
absl::StatusOr<std::vector<StampedPose3D>> ReadTumTrajectory(
    const std::string& path, const TumTrajectoryReadOptions& options = {});

// Parses TUM trajectory text; `name` is used in error messages as the file.
absl::StatusOr<std::vector<StampedPose3D>> ParseTumTrajectory(
    const std::string& content, const std::string& name,
    const TumTrajectoryReadOptions& options = {});

// Writes a TUM trajectory (one header comment line, then one pose per line;
// the quaternion is written as given). INVALID_ARGUMENT when a value is not
// finite (nothing is written then).
absl::Status WriteTumTrajectory(const std::string& path, const std::vector<StampedPose3D>& poses);

// A KITTI pose: the 3x4 row-major [R | t], T_world_camera, t in [m].
using KittiPose = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;

struct KittiPosesReadOptions {
  // Rotations with max |R^T R - I| above this are rejected (KITTI files print
  // 6-7 significant digits; 1e-3 accepts them and catches shuffled columns).
  // A negative value disables the check.
  double rotation_orthonormality_tolerance = 1e-3;
};

// Reads a KITTI poses file: exactly 12 finite numbers per non-blank line.
// Errors as for ReadTumTrajectory ("expected 12 numbers, got 11").
absl::StatusOr<std::vector<KittiPose>> ReadKittiPoses(const std::string& path,
                                                      const KittiPosesReadOptions& options = {});

// Parses KITTI poses text; `name` is used in error messages as the file.
absl::StatusOr<std::vector<KittiPose>> ParseKittiPoses(const std::string& content,
                                                       const std::string& name,
                                                       const KittiPosesReadOptions& options = {});

// Writes one row of 12 numbers per pose. INVALID_ARGUMENT on non-finite input.
absl::Status WriteKittiPoses(const std::string& path, const std::vector<KittiPose>& poses);

}  // namespace signmap::datasets
