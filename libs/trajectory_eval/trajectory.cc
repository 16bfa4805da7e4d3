#include "libs/trajectory_eval/trajectory.h"

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::trajectory_eval {

using datasets::ParseError;
using datasets::ParseFiniteDouble;

Trajectory Trajectory::Subset(const std::vector<size_t>& indices) const {
  Trajectory out;
  out.poses.reserve(indices.size());
  if (has_stamps()) out.stamps_s.reserve(indices.size());
  for (size_t i : indices) {
    out.poses.push_back(poses[i]);
    if (has_stamps()) out.stamps_s.push_back(stamps_s[i]);
  }
  return out;
}

absl::Status Trajectory::Validate() const {
  if (has_stamps() && stamps_s.size() != poses.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("trajectory has ", stamps_s.size(), " stamps for ", poses.size(), " poses"));
  }
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!poses[i].matrix().allFinite() || (has_stamps() && !std::isfinite(stamps_s[i]))) {
      return absl::InvalidArgumentError(absl::StrCat("trajectory entry ", i, " is not finite"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<TrajectoryFormat> ParseTrajectoryFormat(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "euroc") return TrajectoryFormat::kEuroc;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown trajectory format '", name, "' (expected tum, kitti or euroc)"));
}

Trajectory FromTum(const std::vector<datasets::StampedPose3D>& poses) {
  Trajectory out;
  out.poses.reserve(poses.size());
  out.stamps_s.reserve(poses.size());
  for (const auto& p : poses) {
    out.stamps_s.push_back(p.stamp_s);
    out.poses.push_back(p.T_world_sensor());
  }
  return out;
}

Trajectory FromKitti(const std::vector<datasets::KittiPose>& poses,
                     const std::vector<double>& stamps_s) {
  Trajectory out;
  out.stamps_s = stamps_s;
  out.poses.reserve(poses.size());
  for (const auto& p : poses) {
    // Raw matrix, no re-orthonormalisation (see the header).
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.matrix().topRows<3>() = p;
    out.poses.push_back(T);
  }
  return out;
}

absl::StatusOr<Trajectory> ParseEurocCsv(const std::string& content, const std::string& name) {
  static constexpr const char* kFields[8] = {"timestamp", "p_RS_R_x", "p_RS_R_y", "p_RS_R_z",
                                             "q_RS_w",    "q_RS_x",   "q_RS_y",   "q_RS_z"};
  Trajectory out;
  for (const datasets::TextLine& line : datasets::SplitLines(content)) {
    const absl::string_view text = absl::StripAsciiWhitespace(line.text);
    if (text.empty() || text.front() == '#') continue;
    const std::vector<absl::string_view> fields = absl::StrSplit(text, ',');
    if (fields.size() < 8) {
      return ParseError(
          name, line.number, "",
          absl::StrCat("expected at least 8 comma-separated columns, got ", fields.size()));
    }
    double v[8];
    for (int i = 0; i < 8; ++i) {
      ASSIGN_OR_RETURN(v[i], ParseFiniteDouble(absl::StripAsciiWhitespace(fields[i]), name,
                                               line.number, kFields[i]));
    }
    const Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);  // EuRoC stores w first
    if (!(q.norm() > 0.5)) {
      return ParseError(name, line.number, "q_RS_w q_RS_x q_RS_y q_RS_z",
                        absl::StrCat("quaternion norm ", q.norm(), " is not 1"));
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.stamps_s.push_back(v[0] / 1e9);  // ns → s exactly as evo (double, then divide)
    out.poses.push_back(T);
  }
  return out;
}

absl::StatusOr<Trajectory> ReadEurocCsv(const std::string& path) {
  ASSIGN_OR_RETURN(const std::string content, datasets::ReadFileToString(path));
  return ParseEurocCsv(content, path);
}

absl::StatusOr<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum: {
      ASSIGN_OR_RETURN(const auto poses, datasets::ReadTumTrajectory(path));
      return FromTum(poses);
    }
    case TrajectoryFormat::kKitti: {
      ASSIGN_OR_RETURN(const auto poses, datasets::ReadKittiPoses(path));
      return FromKitti(poses);
    }
    case TrajectoryFormat::kEuroc:
      return ReadEurocCsv(path);
  }
  return absl::InvalidArgumentError("unknown trajectory format");
}

absl::StatusOr<std::vector<double>> ReadStamps(const std::string& path) {
  ASSIGN_OR_RETURN(const std::string content, datasets::ReadFileToString(path));
  std::vector<double> stamps;
  for (const datasets::TextLine& line : datasets::SplitLines(content)) {
    const auto fields = datasets::SplitWhitespace(line.text);
    if (fields.empty() || fields.front().front() == '#') continue;
    if (fields.size() != 1) {
      return ParseError(path, line.number, "",
                        absl::StrCat("expected 1 number, got ", fields.size()));
    }
    ASSIGN_OR_RETURN(const double t, ParseFiniteDouble(fields[0], path, line.number, "stamp"));
    stamps.push_back(t);
  }
  return stamps;
}

}  // namespace signmap::trajectory_eval
