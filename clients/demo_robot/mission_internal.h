// Internal to the demo robot: the connected services and the two drives of
// the mission (mapping_run.cc, navigation_run.cc). See mission.h.
#pragma once

#include <memory>
#include <string>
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

// A slam-service session of the mission, deleted when this goes out of scope
// (a robot has at most one; a failed drive must not leave it behind) unless
// Release() was called. Create with StartSession.
class ScopedSession {
 public:
  ScopedSession(SlamServiceClient* slam, std::string id) : slam_(slam), id_(std::move(id)) {}
  ScopedSession(const ScopedSession&) = delete;
  ScopedSession& operator=(const ScopedSession&) = delete;
  ~ScopedSession() {
    if (slam_ != nullptr) slam_->DeleteSession(id_).status().IgnoreError();
  }
  // The caller deletes the session itself (to read what DeleteSession returns).
  void Release() { slam_ = nullptr; }

 private:
  SlamServiceClient* slam_;
  std::string id_;
};

// Creates session `session_id` of the mission's robot on maps/{map_id} with
// `laser`, and `initial_pose` (map frame) when given.
absl::StatusOr<std::unique_ptr<ScopedSession>> StartSession(
    const MissionOptions& o, Services* services, const std::string& session_id,
    v1::SessionMode mode, const v1::LaserDescription& laser,
    const Pose2D* initial_pose = nullptr);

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
