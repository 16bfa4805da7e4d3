#include "libs/datasets/trajectory_io.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::datasets {
namespace {

constexpr const char* kTumFields[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};

bool IsCommentOrBlank(absl::string_view line) {
  const auto fields = SplitWhitespace(line);
  return fields.empty() || fields.front().front() == '#';
}

}  // namespace

absl::StatusOr<std::vector<StampedPose3D>> ParseTumTrajectory(
    const std::string& content, const std::string& name, const TumTrajectoryReadOptions& options) {
  std::vector<StampedPose3D> poses;
  for (const TextLine& line : SplitLines(content)) {
    if (IsCommentOrBlank(line.text)) continue;
    const auto fields = SplitWhitespace(line.text);
    if (fields.size() != 8) {
      return ParseError(
          name, line.number, "",
          absl::StrCat("expected 8 fields (timestamp tx ty tz qx qy qz qw), got ", fields.size()));
    }
    double v[8];
    for (int i = 0; i < 8; ++i) {
      ASSIGN_OR_RETURN(v[i], ParseFiniteDouble(fields[i], name, line.number, kTumFields[i]));
    }
    StampedPose3D pose;
    pose.stamp_s = v[0];
    pose.position_m = {v[1], v[2], v[3]};
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // Eigen's constructor takes w first
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > options.quaternion_norm_tolerance) {
      return ParseError(name, line.number, "qx qy qz qw",
                        absl::StrCat("quaternion norm ", norm, " is not 1 (tolerance ",
                                     options.quaternion_norm_tolerance, ")"));
    }
    pose.orientation = q.normalized();
    if (options.require_sorted_stamps && !poses.empty() && pose.stamp_s < poses.back().stamp_s) {
      return ParseError(name, line.number, "timestamp",
                        absl::StrCat(FormatDouble(pose.stamp_s), " decreases (previous ",
                                     FormatDouble(poses.back().stamp_s), ")"));
    }
    poses.push_back(pose);
  }
  return poses;
}

absl::StatusOr<std::vector<StampedPose3D>> ReadTumTrajectory(
    const std::string& path, const TumTrajectoryReadOptions& options) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(path));
  return ParseTumTrajectory(content, path, options);
}

absl::Status WriteTumTrajectory(const std::string& path, const std::vector<StampedPose3D>& poses) {
  std::string out = "# timestamp tx ty tz qx qy qz qw\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const StampedPose3D& p = poses[i];
    const double v[8] = {p.stamp_s,         p.position_m.x(),  p.position_m.y(),
                         p.position_m.z(),  p.orientation.x(), p.orientation.y(),
                         p.orientation.z(), p.orientation.w()};
    for (int k = 0; k < 8; ++k) {
      if (!std::isfinite(v[k])) {
        return absl::InvalidArgumentError(
            absl::StrCat(path, ": pose ", i, ": field ", kTumFields[k], " is not finite"));
      }
      absl::StrAppend(&out, k == 0 ? "" : " ", FormatDouble(v[k]));
    }
    out += '\n';
  }
  return WriteStringToFile(path, out);
}

absl::StatusOr<std::vector<KittiPose>> ParseKittiPoses(const std::string& content,
                                                       const std::string& name,
                                                       const KittiPosesReadOptions& options) {
  std::vector<KittiPose> poses;
  for (const TextLine& line : SplitLines(content)) {
    const auto fields = SplitWhitespace(line.text);
    if (fields.empty()) continue;
    if (fields.size() != 12) {
      return ParseError(
          name, line.number, "",
          absl::StrCat("expected 12 numbers (3x4 row-major [R|t]), got ", fields.size()));
    }
    KittiPose pose;
    for (int i = 0; i < 12; ++i) {
      const std::string field = absl::StrCat("r", i / 4 + 1, "c", i % 4 + 1);
      ASSIGN_OR_RETURN(pose(i / 4, i % 4), ParseFiniteDouble(fields[i], name, line.number, field));
    }
    if (options.rotation_orthonormality_tolerance >= 0.0) {
      const Eigen::Matrix3d R = pose.leftCols<3>();
      const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      if (error > options.rotation_orthonormality_tolerance || R.determinant() < 0.0) {
        return ParseError(name, line.number, "R",
                          absl::StrCat("not a rotation (max |R^T R - I| = ", error,
                                       ", det = ", R.determinant(), ")"));
      }
    }
    poses.push_back(pose);
  }
  return poses;
}

absl::StatusOr<std::vector<KittiPose>> ReadKittiPoses(const std::string& path,
                                                      const KittiPosesReadOptions& options) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(path));
  return ParseKittiPoses(content, path, options);
}

absl::Status WriteKittiPoses(const std::string& path, const std::vector<KittiPose>& poses) {
  std::string out;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!poses[i].allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": pose ", i, " is not finite"));
    }
    for (int k = 0; k < 12; ++k) {
      absl::StrAppend(&out, k == 0 ? "" : " ", FormatDouble(poses[i](k / 4, k % 4)));
    }
    out += '\n';
  }
  return WriteStringToFile(path, out);
}

}  // namespace signmap::datasets
