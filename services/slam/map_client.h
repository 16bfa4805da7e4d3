// MapClient — what the slam-service needs from map-service, over the
// generated signmap.v1.MapService stub: make sure a map exists, load its
// latest grid, store a grid version, laser and visual keyframes and map
// points, and load the visual map back for localization. Every call has a
// deadline; errors keep map-service's status code and name the call
// ("map-service GetOccupancyGrid(maps/x): …").
//
// Thread safety: the stub is thread-safe; so is MapClient.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "libs/datasets/occupancy_map_io.h"
#include "libs/vslam/map_io.h"
#include "services/slam/slam_session.h"
#include "services/slam/visual_map_check.h"
#include "signmap/v1/map_service.grpc.pb.h"

namespace signmap::slam_service {

class MapClient {
 public:
  MapClient(std::shared_ptr<v1::MapService::StubInterface> stub, absl::Duration timeout)
      : stub_(std::move(stub)), timeout_(timeout) {}

  struct MapCounts {
    int64_t keyframes = 0;
    int64_t map_points = 0;
    int64_t visual_keyframes = 0;  // keyframes with features (Map.visual_keyframe_count)
  };
  // Creates map `map_id` when missing; returns its keyframe and map-point
  // counts (new ids continue after them).
  absl::StatusOr<MapCounts> EnsureMap(const std::string& map_id);
  // The counts of existing map `map_id` (GetMap); NOT_FOUND when missing.
  absl::StatusOr<MapCounts> GetCounts(const std::string& map_id);

  struct LoadedGrid {
    datasets::OccupancyGrid grid;
    int64_t version = 0;
  };
  // The latest grid of `map_id`; NOT_FOUND when the map or its grid is missing.
  absl::StatusOr<LoadedGrid> LoadGrid(const std::string& map_id);

  // PutOccupancyGrid; returns the new version.
  absl::StatusOr<int64_t> PutGrid(const std::string& map_id, const datasets::OccupancyGrid& grid);

  // BatchCreateKeyframes in batches of at most 1000, request ids
  // "<request_id_prefix>-<first id>-<last id>" so a retried batch is
  // replayed, not duplicated. Keyframe poses are T_map_base lifted to 3D
  // (z = 0). Returns after the first failing batch with its status.
  absl::Status PutKeyframes(const std::string& map_id, const std::string& request_id_prefix,
                            const std::vector<TrajectoryEntry>& keyframes);

  // Visual keyframes (pose T_map_camera, BoW vector, features: keypoints,
  // descriptors, point ids, the camera id and intrinsics) with BatchCreateKeyframes and map points with
  // BatchCreateMapPoints, in batches of at most `batch_size` (keyframe
  // batches also below kMaxKeyframeBatchBytes), request ids
  // "<prefix>-vkf-<first>-<last>" and
  // "<prefix>-mp-<first>-<last>". `on_stored` is called after every
  // successful batch with its keyframe ids and point ids (so a retry can
  // skip them). Returns after the first failing batch with its status.
  absl::Status PutVisualMap(
      const std::string& map_id, const std::string& request_id_prefix,
      const VisualMapExport& visual_map, size_t batch_size,
      const std::function<void(const std::vector<int64_t>&, const std::vector<int64_t>&)>&
          on_stored);

  // Encoded size a keyframe batch stays under (gRPC's default receive limit
  // is 4 MB; a keyframe with 1,000 features is ~60 kB).
  static constexpr size_t kMaxKeyframeBatchBytes = 3 << 20;

  // The visual map stored in `map_id`, for a LOCALIZATION session: every
  // keyframe with features (ListKeyframes; laser keyframes have none and are
  // skipped) and every point with a 32-byte descriptor (ListMapPoints), as
  // vslam::MapData in `map` (T_cw = T_map_camera⁻¹, stamps in seconds since
  // the epoch, ids as stored), and the cameras the visual keyframes were
  // taken with (one entry per distinct camera id + intrinsics, in keyframe
  // order; see visual_map_check.h). ListKeyframes is paged until the token
  // is empty (pages are cut by size as well as count). A feature's link to
  // a point that is not loaded becomes "none" (counted in dropped_links). Errors keep
  // map-service's code (NOT_FOUND for an unknown map); a stored keyframe
  // whose features are inconsistent is FAILED_PRECONDITION naming it.
  struct LoadedVisualMap {
    vslam::MapData data;
    int64_t listed_keyframes = 0;  // all keyframes, laser ones included
    int64_t listed_points = 0;
    int64_t dropped_links = 0;
    std::vector<StoredCamera> cameras;
  };
  absl::StatusOr<LoadedVisualMap> LoadVisualMap(const std::string& map_id);

 private:
  void SetDeadline(grpc::ClientContext* context) const;

  std::shared_ptr<v1::MapService::StubInterface> stub_;
  absl::Duration timeout_;
};

}  // namespace signmap::slam_service
