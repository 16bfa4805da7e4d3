// SlamServiceImpl's guards of "one visual map per map": a MAPPING session
// is refused next to a live MAPPING session on the same map when either has
// a camera, and on a map that already holds a visual map (see
// slam_service.h and docs/slam-service.md "One visual map per map").
#include "absl/strings/str_cat.h"
#include "services/slam/slam_service.h"

namespace signmap::slam_service {

absl::Status SlamServiceImpl::CheckNoOverlappingMapping(const SessionConfig& config) const {
  if (config.mode != SessionMode::kMapping) return absl::OkStatus();
  auto overlaps = [&](const std::string& id, const std::string& map_id, SessionMode mode,
                      bool camera) -> absl::Status {
    if (mode != SessionMode::kMapping || map_id != config.map_id) return absl::OkStatus();
    if (!camera && !config.camera) return absl::OkStatus();  // laser only: grid versions
    return absl::FailedPreconditionError(absl::StrCat(
        "session.map: maps/", config.map_id, " is being mapped by sessions/", id,
        camera ? " with a camera" : "",
        "; two MAPPING sessions on one map, one of them with a camera, would anchor their grids "
        "and visual map in different map frames. Map into another map, or wait for sessions/",
        id, " to end"));
  };
  for (const auto& [id, s] : sessions_) {
    const SessionConfig& c = s->config();
    if (absl::Status st = overlaps(id, c.map_id, c.mode, c.camera.has_value()); !st.ok()) {
      return st;
    }
  }
  for (const auto& [id, p] : pending_) {
    if (absl::Status st = overlaps(id, p.map_id, p.mode, p.camera); !st.ok()) return st;
  }
  return absl::OkStatus();
}

absl::Status SlamServiceImpl::VisualMapExists(const SessionConfig& config,
                                              const MapClient::MapCounts& counts) const {
  return absl::FailedPreconditionError(absl::StrCat(
      "session.map: maps/", config.map_id, " already holds a visual map (",
      counts.visual_keyframes,
      " visual keyframes from an earlier MAPPING session with a camera); a new MAPPING session "
      "would anchor its grid",
      config.camera ? " and visual map" : "",
      " in a map frame of its own, which would not agree with the stored visual map. Map into a "
      "new map, or DeleteMap maps/",
      config.map_id, " first; to use the stored map, create a LOCALIZATION session"));
}

}  // namespace signmap::slam_service
