// Internal to the demo robot: the connected services and the two drives of
// the mission (mapping_run.cc, navigation_run.cc). See mission.h.
#pragma once

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/demo_robot/mission.h"
#include "clients/demo_robot/service_clients.h"
#include "libs/sim/laser.h"
#include "libs/sim/robot.h"
#include "libs/sim/world.h"

namespace signmap::demo_robot {

struct Services {
  std::shared_ptr<grpc::Channel> ocr_channel;
  std::unique_ptr<MapServiceClient> map;
  std::unique_ptr<SlamServiceClient> slam;
};

// The simulated laser as `signmap sim drive` builds it (noise by difficulty,
// seed MixSeed(seed, salt)).
absl::StatusOr<sim::LaserSimulator> MakeLaser(const sim::World& world, const MissionOptions& o,
                                              uint64_t salt);
// The robot likewise (odometry noise by difficulty, seed MixSeed(seed, salt)).
sim::DiffDriveRobot MakeRobot(const sim::World& world, const MissionOptions& o, uint64_t salt,
                              const Pose2D& start);

// Step 1. Recreates the map, drives, reads, writes; fills `door_events`
// (map frame) with the session's door-area events.
absl::StatusOr<MappingSummary> RunMappingDrive(const MissionOptions& options,
                                               const sim::World& world, Services* services,
                                               std::vector<v1::DoorAreaEvent>* door_events);

// Steps 3 and 4, to the goal in front of `goal.door_m`.
absl::StatusOr<NavigationSummary> RunNavigation(const MissionOptions& options,
                                                const sim::World& world, Services* services,
                                                const QueryResult& goal);

}  // namespace signmap::demo_robot
