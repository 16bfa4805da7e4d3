#include "libs/datasets/carmen_log.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::datasets {
namespace {

// Beam spacing CARMEN assumes for old-style laser lines
// (carmen_laser_guess_angle_increment in readlog.c).
double GuessAngleIncrement(int num_beams) {
  if (num_beams == 180 || num_beams == 181) return M_PI / 180.0;
  if (num_beams == 360 || num_beams == 361) return M_PI / 360.0;
  if (num_beams == 400 || num_beams == 401) return M_PI / 720.0;
  return num_beams > 1 ? M_PI / (num_beams - 1) : 0.0;
}

float ToRep117(double reading_m, const CarmenReadOptions& options) {
  if (reading_m <= 0.0) return std::numeric_limits<float>::quiet_NaN();
  if (reading_m >= options.max_range_m) return std::numeric_limits<float>::infinity();
  if (reading_m < options.range_min_m) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(reading_m);
}

absl::StatusOr<Pose2D> ParsePose(const std::vector<absl::string_view>& f, size_t first,
                                 const std::string& name, int line, absl::string_view prefix) {
  Pose2D pose;
  ASSIGN_OR_RETURN(pose.x_m, ParseFiniteDouble(f[first], name, line, absl::StrCat(prefix, "x")));
  ASSIGN_OR_RETURN(pose.y_m,
                   ParseFiniteDouble(f[first + 1], name, line, absl::StrCat(prefix, "y")));
  ASSIGN_OR_RETURN(const double theta,
                   ParseFiniteDouble(f[first + 2], name, line, absl::StrCat(prefix, "theta")));
  pose.yaw_rad = WrapAngleRad(theta);
  return pose;
}

absl::StatusOr<CarmenScan> ParseFlaser(const std::vector<absl::string_view>& f,
                                       const std::string& name, int line,
                                       const CarmenReadOptions& options) {
  if (f.size() < 2) return ParseError(name, line, "FLASER", "missing beam count");
  ASSIGN_OR_RETURN(const int n, ParseInt(f[1], name, line, "FLASER num_readings"));
  if (n < 1 || n > options.max_beams) {
    return ParseError(name, line, "FLASER num_readings",
                      absl::StrCat(n, " is outside [1, ", options.max_beams, "]"));
  }
  const size_t expected = static_cast<size_t>(n) + 11;
  if (f.size() != expected) {
    return ParseError(name, line, "FLASER",
                      absl::StrCat("expected ", expected, " fields for ", n,
                                   " readings (FLASER n r1..rn x y theta odom_x odom_y "
                                   "odom_theta ipc_stamp host logger_stamp), got ",
                                   f.size()));
  }
  CarmenScan out;
  out.line = line;
  LaserScan& scan = out.scan;
  scan.angle_increment_rad = GuessAngleIncrement(n);
  scan.angle_min_rad = -M_PI / 2.0;
  scan.angle_max_rad = scan.angle_min_rad + scan.angle_increment_rad * (n - 1);
  scan.range_min_m = options.range_min_m;
  scan.range_max_m = options.max_range_m;
  scan.ranges_m.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    ASSIGN_OR_RETURN(const double r, ParseFiniteDouble(f[2 + i], name, line,
                                                       absl::StrCat("FLASER range[", i, "]")));
    scan.ranges_m[static_cast<size_t>(i)] = ToRep117(r, options);
  }
  const size_t p = 2 + static_cast<size_t>(n);
  ASSIGN_OR_RETURN(out.pose_world_base, ParsePose(f, p, name, line, "FLASER "));
  ASSIGN_OR_RETURN(out.pose_odom_base, ParsePose(f, p + 3, name, line, "FLASER odom_"));
  ASSIGN_OR_RETURN(scan.stamp_s, ParseFiniteDouble(f[p + 6], name, line, "FLASER ipc_stamp"));
  ASSIGN_OR_RETURN(out.logger_stamp_s,
                   ParseFiniteDouble(f[p + 8], name, line, "FLASER logger_stamp"));
  return out;
}

absl::StatusOr<Odometry> ParseOdom(const std::vector<absl::string_view>& f, const std::string& name,
                                   int line) {
  if (f.size() != 10) {
    return ParseError(name, line, "ODOM",
                      absl::StrCat("expected 10 fields (ODOM x y theta tv rv accel ipc_stamp "
                                   "host logger_stamp), got ",
                                   f.size()));
  }
  Odometry odom;
  ASSIGN_OR_RETURN(odom.pose_odom_base, ParsePose(f, 1, name, line, "ODOM "));
  ASSIGN_OR_RETURN(odom.linear_velocity_m_s, ParseFiniteDouble(f[4], name, line, "ODOM tv"));
  ASSIGN_OR_RETURN(odom.angular_velocity_rad_s, ParseFiniteDouble(f[5], name, line, "ODOM rv"));
  ASSIGN_OR_RETURN(const double accel, ParseFiniteDouble(f[6], name, line, "ODOM accel"));
  (void)accel;  // validated, but Odometry has no acceleration field
  ASSIGN_OR_RETURN(odom.stamp_s, ParseFiniteDouble(f[7], name, line, "ODOM ipc_stamp"));
  return odom;
}

}  // namespace

absl::StatusOr<CarmenLog> ParseCarmenLog(const std::string& content, const std::string& name,
                                         const CarmenReadOptions& options) {
  if (!(options.max_range_m > options.range_min_m) || !std::isfinite(options.max_range_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("CarmenReadOptions: max_range_m (", options.max_range_m,
                     ") must be finite and above range_min_m (", options.range_min_m, ")"));
  }
  CarmenLog log;
  for (const TextLine& line : SplitLines(content)) {
    const auto f = SplitWhitespace(line.text);
    if (f.empty() || f.front().front() == '#') continue;
    const absl::string_view type = f.front();
    if (type == "FLASER") {
      ASSIGN_OR_RETURN(CarmenScan scan, ParseFlaser(f, name, line.number, options));
      scan.odometry_before = log.odometry.size();
      log.scans.push_back(std::move(scan));
    } else if (type == "ODOM") {
      ASSIGN_OR_RETURN(Odometry odom, ParseOdom(f, name, line.number));
      log.odometry.push_back(odom);
    } else if (type == "PARAM") {
      if (f.size() < 3)
        return ParseError(name, line.number, "PARAM", "expected a name and a value");
      log.params[std::string(f[1])] = std::string(f[2]);
    } else {
      ++log.skipped_messages[std::string(type)];
    }
  }
  return log;
}

absl::StatusOr<CarmenLog> ReadCarmenLog(const std::string& path, const CarmenReadOptions& options) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(path));
  return ParseCarmenLog(content, path, options);
}

std::vector<Pose2D> OdometryIncrements(const CarmenLog& log) {
  std::vector<Pose2D> increments;
  for (size_t k = 0; k + 1 < log.scans.size(); ++k) {
    const size_t begin = log.scans[k].odometry_before;
    const size_t end = log.scans[k + 1].odometry_before;
    if (end > begin && end <= log.odometry.size()) {
      increments.push_back(log.scans[k].pose_world_base.Inverse() *
                           log.odometry[end - 1].pose_odom_base);
    } else {
      increments.push_back(Pose2D{});
    }
  }
  return increments;
}

}  // namespace signmap::datasets
