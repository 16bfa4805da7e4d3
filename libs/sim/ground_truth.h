// Ground truth of a world, in the form evaluations need: 3D plate poses with
// their texts, door poses, signs and zones; and writers for the data-set
// folder (plates.yaml, plates.txt, doors.txt, zones.txt).
//
// Frame `map` (REP-103), metres. A plate or sign is a rectangle on the wall
// plane; `normal_map` points out of the wall into the free space; corners are
// ordered top-left, top-right, bottom-right, bottom-left as seen by a viewer in
// front of it (the order of VisibleText::corners_px in camera.h). Thread-safe
// (pure functions).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "libs/sim/world.h"

namespace signmap::sim {

struct PlateGroundTruth {
  int door_index = -1;  // into World::doors
  std::string door_id;
  std::vector<std::string> lines;              // the true text, top to bottom
  Eigen::Vector3d center_map{0, 0, 0};         // [m]
  Eigen::Vector3d normal_map{0, 0, 1};         // unit, horizontal, into free space
  std::array<Eigen::Vector3d, 4> corners_map;  // TL, TR, BR, BL [m]
  double width_m = 0, height_m = 0;
};

struct SignGroundTruth {
  int sign_index = -1;  // into World::signs
  std::string id;
  SignKind kind = SignKind::kLabel;
  std::vector<std::string> lines;
  Eigen::Vector3d center_map{0, 0, 0};
  Eigen::Vector3d normal_map{0, 0, 1};
  std::array<Eigen::Vector3d, 4> corners_map;
};

struct DoorGroundTruth {
  int door_index = -1;
  std::string id;
  Eigen::Vector2d center_map{0, 0};  // middle of the opening on the wall line [m]
  Eigen::Vector2d normal_map{0, 1};  // into the corridor
  double width_m = 0, recess_depth_m = 0;
  // The pose a robot takes to face the door from the corridor midline side:
  // on the opening's centre line, `standoff_m` in front, yaw toward the door.
  Pose2D facing_pose;
};

// Every plate of the world, in World::doors order.
std::vector<PlateGroundTruth> PlateGroundTruths(const World& world);
// Every sign, in World::signs order.
std::vector<SignGroundTruth> SignGroundTruths(const World& world);
// Every door; facing poses `standoff_m` in front of the opening.
std::vector<DoorGroundTruth> DoorGroundTruths(const World& world, double standoff_m = 0.6);

// The label of the first zone containing p, or "" when none does.
std::string ZoneLabelAt(const World& world, const Eigen::Vector2d& p);

// plates.yaml: a list of {door_id, lines, center, normal, corners, width_m,
// height_m} plus the signs, for tools. Deterministic.
std::string PlatesToYaml(const World& world);
// plates.txt: one line per plate, "# door_id cx cy cz nx ny nz
// tl_x tl_y tl_z tr_x … bl_z text" with the lines joined by " | ".
std::string PlatesToText(const World& world);

// Writes plates.yaml, plates.txt, doors.txt ("# door_id cx cy nx ny width_m
// recess_depth_m") and zones.txt ("# zone_id label x_min y_min x_max y_max")
// into `dir`, which must exist.
absl::Status WriteGroundTruth(const World& world, const std::string& dir);

}  // namespace signmap::sim
