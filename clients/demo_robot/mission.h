// The demo robot's mission (the project's main job, scripts/demo.sh): a
// simulated robot (libs/sim world, laser, camera, odometry, drive) uses the
// real services over gRPC —
//   1. mapping (mapping_run.cc): a MAPPING session in slam-service fed by the
//      Track stream (laser scans + odometry at scan_rate_hz); while the
//      camera pans to a doorplate (libs/sim plate_look.h) frames go to
//      ocr-service StreamReadSigns; each read line is placed on the wall
//      (libs/placement: camera ray ∩ laser scan, with the slam-service pose)
//      and written to map-service as a text observation; DeleteSession
//      stores the grid;
//   2. queries (mission.cc): SearchPlaces on map-service for free text, the
//      best landmark compared with the simulator's true plate, and the door
//      beside it found among slam-service's door-area events;
//   3. localization and 4. go-to (navigation_run.cc): a LOCALIZATION session
//      on the stored grid with the robot started elsewhere (initial guess =
//      truth + a fixed error), A* (libs/planning) on the stored grid from the
//      localized pose to a goal in front of the found door, a pure-pursuit
//      follower driving on the localized pose.
//
// Frames: map (REP-103) = the world frame of the simulator (the MAPPING
// session's map frame is odom at its first scan, and the simulated odom
// starts at the true start pose). Metres, radians, seconds of simulator time.
//
// Thread safety: RunMission is one call at a time per process (it owns the
// streams it opens).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "libs/common/sensor_types.h"
#include "libs/sim/camera.h"

namespace signmap::demo_robot {

struct MissionOptions {
  // Service addresses, host:port.
  std::string ocr_address = "localhost:50052";
  std::string map_address = "localhost:50053";
  std::string slam_address = "localhost:50054";
  absl::Duration rpc_timeout = absl::Seconds(30);      // every unary call
  absl::Duration connect_timeout = absl::Seconds(10);  // waiting for each service

  std::string world = "hotel5";  // a built-in world or a YAML path (sim::LoadWorld)
  std::string map_id = "demo";   // map-service map, recreated at the start
  std::string robot_id = "demo-robot";
  uint64_t seed = 1;  // laser, odometry and camera noise
  sim::Difficulty difficulty = sim::Difficulty::kEasy;

  // Mapping drive: from mapping_start along mapping_waypoints (map [m]).
  // Empty waypoints = the world's tour up to its first turn-back point
  // (hotel5: the far end of the corridor); use_world_start = start at the
  // world's start pose.
  bool use_world_start = true;
  Pose2D mapping_start;
  std::vector<Eigen::Vector2d> mapping_waypoints;
  double scan_rate_hz = 10.0;  // Track stream: scans and odometry, (0, 50]
  double frame_rate_hz = 3.0;  // camera frames while looking at a plate, (0, 10]
  double control_rate_hz = 50.0;
  int jpeg_quality = 90;     // frames sent to ocr-service, [1, 100]
  double max_drive_s = 600;  // safety stop of each drive [s of simulator time]

  // Free-text queries to SearchPlaces; the first match of `goal_query` is the
  // goal of the go-to step (goal_query need not be in `queries`).
  std::vector<std::string> queries = {"room 512"};
  std::string goal_query = "room 512";
  // A best match whose normalized score (SearchPlaces, [0, 1]) is below this
  // counts as not found: a partial overlap ("510" for "room 512" scores
  // 0.25, the exact "512" 0.38 since "room" is part of the query).
  double min_match_score = 0.3;

  // Localization: the robot's true start and the error of its initial guess
  // (guess = truth ⊕ error, in the map frame: dx, dy [m], dyaw [rad]).
  Pose2D localization_start{38.0, 0.3, M_PI};
  Pose2D initial_guess_error{0.20, -0.12, 0.05};
  int settle_scans = 20;  // scans standing still before planning

  double goal_standoff_m = 0.6;  // goal: this far in front of the door, into the corridor [m]
  std::ostream* log = nullptr;   // progress; null = quiet

  absl::Status Validate() const;
};

// Where a query led.
struct QueryResult {
  std::string query;
  bool found = false;
  std::string text;      // best landmark's text
  int observations = 0;  // its member observations
  double normalized_score = 0;
  Eigen::Vector2d landmark_m = Eigen::Vector2d::Zero();  // on the wall, map [m]
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();      // wall normal into the corridor
  // The door beside the plate: the nearest door-area event of the mapping
  // session on the same wall (door_from_events), else the plate itself.
  bool door_from_events = false;
  Eigen::Vector2d door_m = Eigen::Vector2d::Zero();
  // Truth: the world's plate whose text matches the query (has_truth).
  bool has_truth = false;
  std::string truth_door_id;
  Eigen::Vector2d true_plate_m = Eigen::Vector2d::Zero(), true_door_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d true_door_normal = Eigen::Vector2d::Zero();
  double plate_error_m = 0;  // |landmark − true plate| [m]
  double door_error_m = 0;   // |door − true door| [m]
};

struct MappingSummary {
  double distance_m = 0, duration_s = 0;
  int scans = 0, scans_matched = 0;
  double ate_rmse_m = 0, max_error_m = 0;  // slam-service pose vs truth at the scans [m]
  int frames_sent = 0, frames_failed = 0;
  int lines_read = 0, lines_placed = 0;
  int observations = 0, landmarks = 0;
  int door_events = 0;
  int64_t grid_version = 0, keyframes_stored = 0;
  int grid_width = 0, grid_height = 0;
  double grid_resolution_m = 0;
};

struct NavigationSummary {
  Pose2D start_truth, initial_guess;
  double guess_error_m = 0, guess_error_rad = 0;
  double settled_error_m = 0, settled_error_rad = 0;  // after settle_scans
  bool planned = false;
  std::string plan_error;                                 // why no path, when !planned
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();       // from the map (query + door events)
  Eigen::Vector2d true_goal_m = Eigen::Vector2d::Zero();  // the same standoff from the true door
  double path_length_m = 0;
  int path_waypoints = 0;
  long expanded_cells = 0;
  bool reached = false;  // the follower finished before max_drive_s
  double driven_m = 0, drive_s = 0;
  int scans = 0, scans_matched = 0;
  double track_rmse_m = 0, track_max_error_m = 0;  // localization pose vs truth while driving [m]
  double final_error_m = 0;                        // localization vs truth at the end [m]
  Pose2D final_truth;
  double final_to_goal_m = 0;       // true final position to the map goal [m]
  double final_to_true_goal_m = 0;  // … to the goal in front of the true door [m]
  double final_to_true_door_m = 0;  // … to the true door's centre [m]
};

struct MissionResult {
  std::string world;
  MappingSummary mapping;
  std::vector<QueryResult> queries;
  QueryResult goal;
  NavigationSummary navigation;
  double wall_s = 0;
};

// Runs the four steps. Errors: INVALID_ARGUMENT (options), NOT_FOUND (world;
// goal_query matches no landmark), UNAVAILABLE (a service is not reachable)
// and the services' statuses. A failed plan is not an error: it is reported
// in navigation.plan_error.
absl::StatusOr<MissionResult> RunMission(const MissionOptions& options);

// The printed summary (a few lines per step).
std::string FormatSummary(const MissionOptions& options, const MissionResult& result);

}  // namespace signmap::demo_robot
