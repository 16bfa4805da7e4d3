// CorridorTracker: turns per-scan corridor features plus a pose stream
// (odometry, or the corrected pose of LaserSlam2D) into door-area events —
// one per door the robot drives past — with the door's side, position and
// extent along the corridor.
//
// Frames: poses are T_odom_laser, the laser in any fixed frame called `odom`
// here (odometry's odom, or map when fed SLAM poses); events are in that
// frame. "Along" positions are the robot's path length [m] since the first
// Update, so a door's along_m is where on the route the robot passed it.
//
// How: every scan's complete door gaps near the robot (|centre| <=
// max_observation_distance_m, edge uncertainty <= max_extent_uncertainty_m)
// are placed in odom and associated with open tracks (same side, centres
// within association_distance_m). A track becomes an event once the robot
// has driven past it — its position along the corridor (from the pose, so
// also while a 180° laser cannot see the door beside it) was within the
// opening at least once, and it is now finalize_distance_m beyond the far
// edge or has not seen the door for that long — with at least
// min_observations. A door passed twice (there and back) gives two
// events, with opposite sides.
//
// Not thread-safe (one tracker per robot session).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/laser/corridor_features.h"

namespace signmap::laser {

struct CorridorTrackerOptions {
  CorridorFeatureOptions features;
  // Door gaps are used only when their centre is this close along the axis:
  // far doors are sampled too sparsely to place their edges.
  double max_observation_distance_m = 2.5;
  // ... and when the beam spacing at their edges leaves at most this error.
  double max_extent_uncertainty_m = 0.10;
  // Observations whose door centres are closer than this (same side) are one door.
  double association_distance_m = 0.5;
  // A track is closed after the robot drove this far past it (or without seeing it).
  double finalize_distance_m = 1.0;
  // Fewer observations than this are noise (at 10 Hz and 0.5 m/s a door is
  // seen in ~50 scans).
  int min_observations = 3;
  absl::Status Validate() const;
};

// The robot drove past a door.
struct DoorEvent {
  Side side = Side::kLeft;            // relative to the robot's heading while passing
  Eigen::Vector2d center_odom{0, 0};  // centre of the opening on the wall line [m, odom]
  double along_m = 0.0;               // robot path length where it passed the centre [m]
  double begin_along_m = 0.0;         // path length at the opening's rear / front edge [m]
  double end_along_m = 0.0;
  double width_m = 0.0;  // opening width [m]
  double depth_m = 0.0;  // recess depth behind the wall line [m]; +inf when open
  bool open = false;
  double stamp_s = 0.0;  // stamp of the scan nearest to the door centre
  int num_observations = 0;
};

struct CorridorTrackerUpdate {
  CorridorFeatures features;      // of this scan
  std::vector<DoorEvent> events;  // doors finalised by this scan
  double along_m = 0.0;           // path length so far [m]
};

class CorridorTracker {
 public:
  // INVALID_ARGUMENT from options.Validate().
  static absl::StatusOr<CorridorTracker> Create(const CorridorTrackerOptions& options = {});

  // Processes one scan taken at `T_odom_laser`. Errors: INVALID_ARGUMENT for a
  // bad scan (the tracker's state is unchanged) or a non-finite pose
  // ("T_odom_laser: …").
  absl::StatusOr<CorridorTrackerUpdate> Update(const LaserScan& scan, const Pose2D& T_odom_laser);

  // Closes every open track (end of a run) and returns the events among them.
  std::vector<DoorEvent> Flush();

  double along_m() const { return along_m_; }

 private:
  struct Track {
    Side side;
    Eigen::Vector2d center_sum{0, 0};
    double along_sum = 0, begin_sum = 0, end_sum = 0, depth_sum = 0;
    int n = 0;
    bool open = false, beside = false;
    double best_abs_x = 1e9, best_stamp = 0;
    double last_seen_along = 0;
    Eigen::Vector2d Center() const { return center_sum / n; }
  };
  explicit CorridorTracker(const CorridorTrackerOptions& o) : options_(o) {}
  DoorEvent ToEvent(const Track& t) const;

  CorridorTrackerOptions options_;
  std::vector<Track> tracks_;
  bool has_pose_ = false;
  Pose2D last_pose_;
  double along_m_ = 0.0;
  double axis_odom_rad_ = 0.0;  // last corridor axis in odom
  bool has_axis_ = false;
};

}  // namespace signmap::laser
