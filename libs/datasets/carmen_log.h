// Reader for CARMEN text logs (http://carmen.sourceforge.net/logger_playback.html)
// as distributed with the Radish / Freiburg 2D laser data sets, gzip or plain:
//
//   FLASER n r1 … rn x y theta odom_x odom_y odom_theta ipc_stamp host logger_stamp
//   ODOM   x y theta tv rv accel ipc_stamp host logger_stamp
//   PARAM  name value [ipc_stamp host logger_stamp]
//
// Units: metres, radians, seconds; poses are base_link in the log's world
// frame, REP-103 (x forward, y left, yaw counter-clockwise).
// In the "*-corrected" logs (data/carmen_corrected) FLASER x y theta is the
// SLAM-corrected pose — a reference, not independent ground truth — and a
// reset ODOM with stamp 0 equal to that pose follows every FLASER; later ODOM
// lines integrate raw odometry from it (see OdometryIncrements).
//
// FLASER carries no beam geometry; like CARMEN's own reader (readlog.c) the
// scan starts at -pi/2 with 1 deg steps for 180/181 beams, 0.5 deg for
// 360/361, 0.25 deg for 400/401, otherwise pi / (n - 1).
// Other message types (NEFF, RLASER, ROBOTLASER1, …) are not converted; they
// are counted in CarmenLog::skipped_messages so a caller can notice them.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"

namespace signmap::datasets {

struct CarmenReadOptions {
  // Readings >= max_range_m are "no return" and become +inf (REP-117); the
  // scans' range_max_m is set to this. 50 m is CARMEN's localize_max_range
  // (a PARAM in most of these logs) and catches every no-return code found in
  // data/carmen_corrected: 50.0 (aces), ~51 (edmonton, fhw, acapulco,
  // infinite-corridor), 81.83 / 81.91 (SICK LMS codes, intel, csail, fr079…).
  // Exception: orebro marks no return with 32.767 — pass 32.7 for it.
  double max_range_m = 50.0;
  // Readings below this are "too close" and become -inf; readings <= 0 are
  // measurement errors and become NaN.
  double range_min_m = 0.0;
  // Largest beam count accepted on a FLASER line (guards against a corrupt
  // count allocating gigabytes).
  int max_beams = 10000;
};

// One FLASER message.
struct CarmenScan {
  LaserScan scan;             // sensor frame; ranges_m has one entry per beam
  Pose2D pose_world_base;     // FLASER x y theta: the corrected (reference) pose
  Pose2D pose_odom_base;      // FLASER odom_x odom_y odom_theta (as logged)
  double logger_stamp_s = 0;  // the logger's own stamp (last field)
  int line = 0;               // 1-based line in the log, for diagnostics
  // Number of entries of CarmenLog::odometry that precede this scan in the log.
  size_t odometry_before = 0;
};

struct CarmenLog {
  std::vector<CarmenScan> scans;                // FLASER lines in file order
  std::vector<Odometry> odometry;               // ODOM lines in file order (including resets)
  std::map<std::string, std::string> params;    // PARAM name → value (last one wins)
  std::map<std::string, int> skipped_messages;  // message type → lines not converted
};

// Reads a CARMEN log (plain or gzip). An empty log gives empty vectors.
// Errors: NOT_FOUND (missing file), DATA_LOSS (truncated gzip),
// INVALID_ARGUMENT "<file>:<line>: <field>: …" for a malformed FLASER/ODOM
// line (wrong field count for the stated beam count, non-number, NaN/inf) or
// for options with max_range_m <= range_min_m.
absl::StatusOr<CarmenLog> ReadCarmenLog(const std::string& path,
                                        const CarmenReadOptions& options = {});

// Parses log text; `name` is used in error messages as the file.
absl::StatusOr<CarmenLog> ParseCarmenLog(const std::string& content, const std::string& name,
                                         const CarmenReadOptions& options = {});

// Raw odometry motion between consecutive scans, recovered as the source's
// README describes: increment k = inv(corrected_k) ∘ (last ODOM before scan
// k+1), i.e. the motion from scan k to k+1 in the base frame of scan k.
// Returns scans.size() - 1 entries (empty for fewer than 2 scans); when no
// ODOM lies between two scans the increment is the identity.
std::vector<Pose2D> OdometryIncrements(const CarmenLog& log);

}  // namespace signmap::datasets
