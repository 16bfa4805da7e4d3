// MapServiceImpl — the gRPC adapter of signmap.v1.MapService over
// semantic_map::SemanticMap. Each RPC: parse names and convert the request
// (conversions.h) → call the domain, which validates → convert the result →
// map the status. No logic of its own; see SemanticMap for semantics.
//
// Thread safety: gRPC calls the methods concurrently; SemanticMap is
// thread-safe and not owned (it must outlive the service).
#pragma once

#include "libs/semantic_map/semantic_map.h"
#include "signmap/v1/map_service.grpc.pb.h"

namespace signmap::map_service {

// What the adapter itself decides (everything else is SemanticMap's).
struct MapServiceOptions {
  // A ListKeyframes page ends before the keyframe that would take the
  // encoded response above this [bytes] (at least one keyframe is always
  // sent). 3 MiB keeps pages under gRPC's default 4 MiB receive limit, so
  // clients with default channel settings (buf curl, grpcurl) can read them.
  size_t max_keyframe_page_bytes = 3u << 20;
  // INVALID_ARGUMENT naming the field unless in [64 KiB, 64 MiB].
  absl::Status Validate() const;
};

class MapServiceImpl final : public v1::MapService::Service {
 public:
  // `options` must be valid (Validate()).
  explicit MapServiceImpl(semantic_map::SemanticMap* map, MapServiceOptions options = {})
      : map_(map), options_(options) {}

  grpc::Status CreateMap(grpc::ServerContext* context, const v1::CreateMapRequest* request,
                         v1::CreateMapResponse* response) override;
  grpc::Status GetMap(grpc::ServerContext* context, const v1::GetMapRequest* request,
                      v1::GetMapResponse* response) override;
  grpc::Status ListMaps(grpc::ServerContext* context, const v1::ListMapsRequest* request,
                        v1::ListMapsResponse* response) override;
  grpc::Status DeleteMap(grpc::ServerContext* context, const v1::DeleteMapRequest* request,
                         v1::DeleteMapResponse* response) override;
  grpc::Status BatchCreateTextObservations(
      grpc::ServerContext* context, const v1::BatchCreateTextObservationsRequest* request,
      v1::BatchCreateTextObservationsResponse* response) override;
  grpc::Status ListTextObservations(grpc::ServerContext* context,
                                    const v1::ListTextObservationsRequest* request,
                                    v1::ListTextObservationsResponse* response) override;
  grpc::Status ListTextLandmarks(grpc::ServerContext* context,
                                 const v1::ListTextLandmarksRequest* request,
                                 v1::ListTextLandmarksResponse* response) override;
  grpc::Status RemergeLandmarks(grpc::ServerContext* context,
                                const v1::RemergeLandmarksRequest* request,
                                v1::RemergeLandmarksResponse* response) override;
  grpc::Status SearchPlaces(grpc::ServerContext* context, const v1::SearchPlacesRequest* request,
                            v1::SearchPlacesResponse* response) override;
  grpc::Status BatchCreateKeyframes(grpc::ServerContext* context,
                                    const v1::BatchCreateKeyframesRequest* request,
                                    v1::BatchCreateKeyframesResponse* response) override;
  grpc::Status BatchCreateMapPoints(grpc::ServerContext* context,
                                    const v1::BatchCreateMapPointsRequest* request,
                                    v1::BatchCreateMapPointsResponse* response) override;
  grpc::Status ListMapPoints(grpc::ServerContext* context, const v1::ListMapPointsRequest* request,
                             v1::ListMapPointsResponse* response) override;
  grpc::Status ListKeyframes(grpc::ServerContext* context, const v1::ListKeyframesRequest* request,
                             v1::ListKeyframesResponse* response) override;
  grpc::Status PutOccupancyGrid(grpc::ServerContext* context,
                                const v1::PutOccupancyGridRequest* request,
                                v1::PutOccupancyGridResponse* response) override;
  grpc::Status GetOccupancyGrid(grpc::ServerContext* context,
                                const v1::GetOccupancyGridRequest* request,
                                v1::GetOccupancyGridResponse* response) override;
  grpc::Status GetTopologicalGraph(grpc::ServerContext* context,
                                   const v1::GetTopologicalGraphRequest* request,
                                   v1::GetTopologicalGraphResponse* response) override;
  grpc::Status BuildTopologicalGraph(grpc::ServerContext* context,
                                     const v1::BuildTopologicalGraphRequest* request,
                                     v1::BuildTopologicalGraphResponse* response) override;

 private:
  semantic_map::SemanticMap* const map_;
  const MapServiceOptions options_;
};

}  // namespace signmap::map_service
