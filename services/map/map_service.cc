#include "services/map/map_service.h"

#include "absl/strings/str_cat.h"
#include "google/protobuf/io/coded_stream.h"
#include "services/map/conversions.h"

namespace signmap::map_service {
namespace {

// Unwraps a StatusOr inside an RPC method, returning its gRPC status on error.
#define SIGNMAP_RPC_ASSIGN_OR_RETURN(lhs, expr) \
  SIGNMAP_RPC_ASSIGN_OR_RETURN_IMPL_(SIGNMAP_RPC_CONCAT_(rpc_or_, __LINE__), lhs, expr)
#define SIGNMAP_RPC_CONCAT_INNER_(a, b) a##b
#define SIGNMAP_RPC_CONCAT_(a, b) SIGNMAP_RPC_CONCAT_INNER_(a, b)
#define SIGNMAP_RPC_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                       \
  if (!tmp.ok()) return ToGrpcStatus(tmp.status());        \
  lhs = std::move(tmp).value()

using semantic_map::PageRequest;

// Room left in a keyframe page for next_page_token (a base64 token of
// "keyframes/<map>\n<id>" is under 120 bytes) and the field tags.
constexpr size_t kPageTokenReserveBytes = 256;

}  // namespace

absl::Status MapServiceOptions::Validate() const {
  if (max_keyframe_page_bytes < (64u << 10) || max_keyframe_page_bytes > (64u << 20)) {
    return absl::InvalidArgumentError("max_keyframe_page_bytes: must be in [64 KiB, 64 MiB]");
  }
  return absl::OkStatus();
}

grpc::Status MapServiceImpl::CreateMap(grpc::ServerContext*, const v1::CreateMapRequest* request,
                                       v1::CreateMapResponse* response) {
  semantic_map::MapInfo map;
  map.map_id = request->map_id();
  map.display_name = request->map().display_name();
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const semantic_map::MapInfo created, map_->CreateMap(map));
  ToProto(created, response->mutable_map());
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::GetMap(grpc::ServerContext*, const v1::GetMapRequest* request,
                                    v1::GetMapResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->name(), "name"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const semantic_map::MapInfo map, map_->GetMap(map_id));
  ToProto(map, response->mutable_map());
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::ListMaps(grpc::ServerContext*, const v1::ListMapsRequest* request,
                                      v1::ListMapsResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      auto page, map_->ListMaps(PageRequest{request->page_size(), request->page_token()}));
  for (const semantic_map::MapInfo& map : page.items) ToProto(map, response->add_maps());
  response->set_next_page_token(page.next_page_token);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::DeleteMap(grpc::ServerContext*, const v1::DeleteMapRequest* request,
                                       v1::DeleteMapResponse*) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->name(), "name"));
  return ToGrpcStatus(map_->DeleteMap(map_id));
}

grpc::Status MapServiceImpl::BatchCreateTextObservations(
    grpc::ServerContext*, const v1::BatchCreateTextObservationsRequest* request,
    v1::BatchCreateTextObservationsResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  // The domain checks the size too; checking first avoids converting a
  // huge batch only to refuse it.
  if (request->observations_size() > map_->options().max_batch_size) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("observations: ", request->observations_size(), " items exceed the limit of ",
                     map_->options().max_batch_size)));
  }
  std::vector<semantic_map::TextObservation> observations;
  observations.reserve(request->observations_size());
  for (int i = 0; i < request->observations_size(); ++i) {
    SIGNMAP_RPC_ASSIGN_OR_RETURN(
        semantic_map::TextObservation o,
        FromProto(request->observations(i), absl::StrCat("observations[", i, "]")));
    observations.push_back(std::move(o));
  }
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      const semantic_map::ObservationBatchResult result,
      map_->AddTextObservations(map_id, request->request_id(), std::move(observations)));
  for (const auto& o : result.observations) ToProto(o, map_id, response->add_observations());
  for (const auto& l : result.landmarks) ToProto(l, map_id, response->add_landmarks());
  response->set_replayed(result.replayed);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::ListTextObservations(grpc::ServerContext*,
                                                  const v1::ListTextObservationsRequest* request,
                                                  v1::ListTextObservationsResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      auto page, map_->ListTextObservations(map_id, {request->page_size(), request->page_token()}));
  for (const auto& o : page.items) ToProto(o, map_id, response->add_text_observations());
  response->set_next_page_token(page.next_page_token);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::ListTextLandmarks(grpc::ServerContext*,
                                               const v1::ListTextLandmarksRequest* request,
                                               v1::ListTextLandmarksResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      auto page, map_->ListTextLandmarks(map_id, {request->page_size(), request->page_token()}));
  for (const auto& l : page.items) ToProto(l, map_id, response->add_text_landmarks());
  response->set_next_page_token(page.next_page_token);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::RemergeLandmarks(grpc::ServerContext*,
                                              const v1::RemergeLandmarksRequest* request,
                                              v1::RemergeLandmarksResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const auto landmarks, map_->RemergeLandmarks(map_id));
  for (const auto& l : landmarks) ToProto(l, map_id, response->add_text_landmarks());
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::SearchPlaces(grpc::ServerContext*,
                                          const v1::SearchPlacesRequest* request,
                                          v1::SearchPlacesResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      const auto results, map_->SearchPlaces(map_id, request->query(), request->max_results()));
  for (const semantic_map::PlaceResult& r : results) {
    v1::PlaceMatch* match = response->add_matches();
    ToProto(r.landmark, map_id, match->mutable_landmark());
    match->set_score(r.score);
    match->set_normalized_score(r.normalized_score);
  }
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::BatchCreateKeyframes(grpc::ServerContext*,
                                                  const v1::BatchCreateKeyframesRequest* request,
                                                  v1::BatchCreateKeyframesResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  if (request->keyframes_size() > map_->options().max_batch_size) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("keyframes: ", request->keyframes_size(), " items exceed the limit of ",
                     map_->options().max_batch_size)));
  }
  std::vector<semantic_map::Keyframe> keyframes;
  for (const v1::Keyframe& k : request->keyframes()) keyframes.push_back(FromProto(k));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      const semantic_map::BatchWriteResult result,
      map_->AddKeyframes(map_id, request->request_id(), std::move(keyframes)));
  for (const int64_t id : result.ids) {
    response->add_keyframe_names(absl::StrCat("maps/", map_id, "/keyframes/", id));
  }
  response->set_replayed(result.replayed);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::BatchCreateMapPoints(grpc::ServerContext*,
                                                  const v1::BatchCreateMapPointsRequest* request,
                                                  v1::BatchCreateMapPointsResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  if (request->map_points_size() > map_->options().max_batch_size) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("map_points: ", request->map_points_size(), " items exceed the limit of ",
                     map_->options().max_batch_size)));
  }
  std::vector<semantic_map::MapPoint> points;
  points.reserve(request->map_points_size());
  for (int i = 0; i < request->map_points_size(); ++i) {
    SIGNMAP_RPC_ASSIGN_OR_RETURN(
        semantic_map::MapPoint p,
        FromProto(request->map_points(i), absl::StrCat("map_points[", i, "]")));
    points.push_back(std::move(p));
  }
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      const semantic_map::BatchWriteResult result,
      map_->AddMapPoints(map_id, request->request_id(), std::move(points)));
  for (const int64_t id : result.ids) {
    response->add_map_point_names(absl::StrCat("maps/", map_id, "/mapPoints/", id));
  }
  response->set_replayed(result.replayed);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::ListMapPoints(grpc::ServerContext*,
                                           const v1::ListMapPointsRequest* request,
                                           v1::ListMapPointsResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      auto page, map_->ListMapPoints(map_id, {request->page_size(), request->page_token()}));
  for (const auto& p : page.items) ToProto(p, map_id, response->add_map_points());
  response->set_next_page_token(page.next_page_token);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::ListKeyframes(grpc::ServerContext*,
                                           const v1::ListKeyframesRequest* request,
                                           v1::ListKeyframesResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(
      auto page, map_->ListKeyframes(map_id, {request->page_size(), request->page_token()}));
  // Cut the page by its encoded size too: keyframes carry up to 10,000
  // features (~600 kB), so 100 of them could pass any message limit. The
  // token then continues after the last keyframe sent.
  size_t bytes = 0;
  for (size_t i = 0; i < page.items.size(); ++i) {
    v1::Keyframe k;
    ToProto(page.items[i], map_id, &k);
    const size_t size = k.ByteSizeLong();
    const size_t field_bytes =
        1 + google::protobuf::io::CodedOutputStream::VarintSize64(size) + size;
    if (i > 0 && bytes + field_bytes + kPageTokenReserveBytes > options_.max_keyframe_page_bytes) {
      response->set_next_page_token(semantic_map::SemanticMap::KeyframePageTokenAfter(
          map_id, page.items[i - 1].id));
      return grpc::Status::OK;
    }
    bytes += field_bytes;
    *response->add_keyframes() = std::move(k);
  }
  response->set_next_page_token(page.next_page_token);
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::PutOccupancyGrid(grpc::ServerContext*,
                                              const v1::PutOccupancyGridRequest* request,
                                              v1::PutOccupancyGridResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  if (!request->has_grid()) {
    return ToGrpcStatus(absl::InvalidArgumentError("grid: required"));
  }
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const semantic_map::OccupancyGrid stored,
                               map_->PutOccupancyGrid(map_id, FromProto(request->grid())));
  response->set_version(stored.version);
  ToProto(stored.update_time, response->mutable_update_time());
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::GetOccupancyGrid(grpc::ServerContext*,
                                              const v1::GetOccupancyGridRequest* request,
                                              v1::GetOccupancyGridResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const semantic_map::OccupancyGrid grid,
                               map_->GetOccupancyGrid(map_id, request->version()));
  ToProto(grid, response->mutable_grid());
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::GetTopologicalGraph(grpc::ServerContext*,
                                                 const v1::GetTopologicalGraphRequest* request,
                                                 v1::GetTopologicalGraphResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const semantic_map::TopologicalGraph graph,
                               map_->GetTopologicalGraph(map_id));
  ToProto(graph, map_id, response->mutable_graph());
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::BuildTopologicalGraph(grpc::ServerContext*,
                                                   const v1::BuildTopologicalGraphRequest* request,
                                                   v1::BuildTopologicalGraphResponse* response) {
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const std::string map_id, ParseMapName(request->parent(), "parent"));
  SIGNMAP_RPC_ASSIGN_OR_RETURN(const semantic_map::TopologicalGraph graph,
                               map_->BuildTopologicalGraph(map_id));
  ToProto(graph, map_id, response->mutable_graph());
  return grpc::Status::OK;
}

}  // namespace signmap::map_service
