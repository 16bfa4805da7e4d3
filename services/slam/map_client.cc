#include "services/slam/map_client.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "services/slam/conversions.h"

namespace signmap::slam_service {
namespace {

absl::Status FromGrpc(const grpc::Status& s, const std::string& call) {
  if (s.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()),
                      absl::StrCat("map-service ", call, ": ", s.error_message()));
}

}  // namespace

void MapClient::SetDeadline(grpc::ClientContext* context) const {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::milliseconds(absl::ToInt64Milliseconds(timeout_)));
}

absl::StatusOr<MapClient::MapCounts> MapClient::EnsureMap(const std::string& map_id) {
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::CreateMapRequest request;
    request.set_map_id(map_id);
    v1::CreateMapResponse response;
    const grpc::Status s = stub_->CreateMap(&context, request, &response);
    if (s.ok()) return MapCounts{response.map().keyframe_count(), response.map().map_point_count()};
    if (s.error_code() != grpc::StatusCode::ALREADY_EXISTS) {
      return FromGrpc(s, absl::StrCat("CreateMap(", map_id, ")"));
    }
  }
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::GetMapRequest request;
  request.set_name(absl::StrCat("maps/", map_id));
  v1::GetMapResponse response;
  const grpc::Status s = stub_->GetMap(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, absl::StrCat("GetMap(maps/", map_id, ")"));
  return MapCounts{response.map().keyframe_count(), response.map().map_point_count()};
}

absl::StatusOr<MapClient::LoadedGrid> MapClient::LoadGrid(const std::string& map_id) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::GetOccupancyGridRequest request;
  request.set_parent(absl::StrCat("maps/", map_id));
  v1::GetOccupancyGridResponse response;
  const grpc::Status s = stub_->GetOccupancyGrid(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, absl::StrCat("GetOccupancyGrid(maps/", map_id, ")"));
  absl::StatusOr<datasets::OccupancyGrid> grid = GridFromProto(response.grid());
  if (!grid.ok()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "map-service returned an unusable grid for maps/", map_id, ": ", grid.status().message()));
  }
  return LoadedGrid{*std::move(grid), response.grid().version()};
}

absl::StatusOr<int64_t> MapClient::PutGrid(const std::string& map_id,
                                           const datasets::OccupancyGrid& grid) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::PutOccupancyGridRequest request;
  request.set_parent(absl::StrCat("maps/", map_id));
  GridToProto(grid, request.mutable_grid());
  v1::PutOccupancyGridResponse response;
  const grpc::Status s = stub_->PutOccupancyGrid(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, absl::StrCat("PutOccupancyGrid(maps/", map_id, ")"));
  return response.version();
}

absl::Status MapClient::PutKeyframes(const std::string& map_id,
                                     const std::string& request_id_prefix,
                                     const std::vector<TrajectoryEntry>& keyframes) {
  constexpr size_t kBatch = 1000;
  for (size_t begin = 0; begin < keyframes.size(); begin += kBatch) {
    const size_t end = std::min(keyframes.size(), begin + kBatch);
    v1::BatchCreateKeyframesRequest request;
    request.set_parent(absl::StrCat("maps/", map_id));
    request.set_request_id(absl::StrCat(request_id_prefix, "-", keyframes[begin].keyframe_id, "-",
                                        keyframes[end - 1].keyframe_id));
    for (size_t i = begin; i < end; ++i) {
      const TrajectoryEntry& k = keyframes[i];
      v1::Keyframe* kf = request.add_keyframes();
      kf->set_keyframe_id(k.keyframe_id);
      *kf->mutable_stamp() = StampToProto(k.stamp_ns);
      kf->mutable_pose()->mutable_position()->set_x_m(k.T_map_base.x_m);
      kf->mutable_pose()->mutable_position()->set_y_m(k.T_map_base.y_m);
      kf->mutable_pose()->mutable_orientation()->set_w(std::cos(0.5 * k.T_map_base.yaw_rad));
      kf->mutable_pose()->mutable_orientation()->set_z(std::sin(0.5 * k.T_map_base.yaw_rad));
    }
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::BatchCreateKeyframesResponse response;
    const grpc::Status s = stub_->BatchCreateKeyframes(&context, request, &response);
    if (!s.ok()) return FromGrpc(s, absl::StrCat("BatchCreateKeyframes(maps/", map_id, ")"));
  }
  return absl::OkStatus();
}

absl::Status MapClient::PutVisualMap(
    const std::string& map_id, const std::string& request_id_prefix,
    const VisualMapExport& visual_map, size_t batch_size,
    const std::function<void(const std::vector<int64_t>&, const std::vector<int64_t>&)>&
        on_stored) {
  batch_size = std::max<size_t>(1, batch_size);
  const std::vector<VisualMapExport::Keyframe>& kfs = visual_map.keyframes;
  for (size_t begin = 0; begin < kfs.size(); begin += batch_size) {
    const size_t end = std::min(kfs.size(), begin + batch_size);
    v1::BatchCreateKeyframesRequest request;
    request.set_parent(absl::StrCat("maps/", map_id));
    request.set_request_id(
        absl::StrCat(request_id_prefix, "-vkf-", kfs[begin].id, "-", kfs[end - 1].id));
    std::vector<int64_t> ids;
    for (size_t i = begin; i < end; ++i) {
      v1::Keyframe* kf = request.add_keyframes();
      kf->set_keyframe_id(kfs[i].id);
      *kf->mutable_stamp() = StampToProto(kfs[i].stamp_ns);
      Pose3ToProto(kfs[i].T_map_camera, kf->mutable_pose());
      for (const bow::BowEntry& e : kfs[i].bow) {
        v1::BowEntry* b = kf->add_bow_vector();
        b->set_word_id(e.word);
        b->set_weight(e.weight);
      }
      ids.push_back(kfs[i].id);
    }
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::BatchCreateKeyframesResponse response;
    const grpc::Status s = stub_->BatchCreateKeyframes(&context, request, &response);
    if (!s.ok()) return FromGrpc(s, absl::StrCat("BatchCreateKeyframes(maps/", map_id, ")"));
    on_stored(ids, {});
  }
  const std::vector<VisualMapExport::Point>& pts = visual_map.points;
  for (size_t begin = 0; begin < pts.size(); begin += batch_size) {
    const size_t end = std::min(pts.size(), begin + batch_size);
    v1::BatchCreateMapPointsRequest request;
    request.set_parent(absl::StrCat("maps/", map_id));
    request.set_request_id(
        absl::StrCat(request_id_prefix, "-mp-", pts[begin].id, "-", pts[end - 1].id));
    std::vector<int64_t> ids;
    for (size_t i = begin; i < end; ++i) {
      v1::MapPoint* p = request.add_map_points();
      p->set_map_point_id(pts[i].id);
      p->mutable_position()->set_x_m(pts[i].p_map.x());
      p->mutable_position()->set_y_m(pts[i].p_map.y());
      p->mutable_position()->set_z_m(pts[i].p_map.z());
      for (int64_t k : pts[i].keyframe_ids) p->add_keyframe_ids(k);
      p->set_feature_descriptor(pts[i].descriptor);
      ids.push_back(pts[i].id);
    }
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::BatchCreateMapPointsResponse response;
    const grpc::Status s = stub_->BatchCreateMapPoints(&context, request, &response);
    if (!s.ok()) return FromGrpc(s, absl::StrCat("BatchCreateMapPoints(maps/", map_id, ")"));
    on_stored({}, ids);
  }
  return absl::OkStatus();
}

}  // namespace signmap::slam_service
