#include "services/slam/map_client.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "services/slam/conversions.h"

namespace signmap::slam_service {
namespace {

absl::Status FromGrpc(const grpc::Status& s, const std::string& call) {
  if (s.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()),
                      absl::StrCat("map-service ", call, ": ", s.error_message()));
}

// One exported keyframe with its features, keypoint by keypoint.
void VisualKeyframeToProto(const VisualMapExport::Keyframe& k, const std::string& camera_id,
                           const CameraIntrinsics& intrinsics, v1::Keyframe* out) {
  out->set_keyframe_id(k.id);
  *out->mutable_stamp() = StampToProto(k.stamp_ns);
  Pose3ToProto(k.T_map_camera, out->mutable_pose());
  for (const bow::BowEntry& e : k.bow) {
    v1::BowEntry* b = out->add_bow_vector();
    b->set_word_id(e.word);
    b->set_weight(e.weight);
  }
  out->set_camera_id(camera_id);
  if (intrinsics.IsCalibrated()) {
    v1::KeyframeCamera* c = out->mutable_camera();
    c->set_width_px(static_cast<uint32_t>(intrinsics.width_px));
    c->set_height_px(static_cast<uint32_t>(intrinsics.height_px));
    c->set_fx_px(intrinsics.fx);
    c->set_fy_px(intrinsics.fy);
    c->set_cx_px(intrinsics.cx);
    c->set_cy_px(intrinsics.cy);
    if (intrinsics.HasDistortion()) {
      for (double d : {intrinsics.k1, intrinsics.k2, intrinsics.p1, intrinsics.p2, intrinsics.k3}) {
        c->add_distortion(d);
      }
    }
  }
  const bool descriptors_ok = k.descriptors.type() == CV_8UC1 && k.descriptors.cols == 32 &&
                              static_cast<size_t>(k.descriptors.rows) == k.keypoints.size() &&
                              k.map_point_ids.size() == k.keypoints.size();
  if (!descriptors_ok) return;  // never from CameraStream::Export; stored without features
  out->mutable_features()->Reserve(static_cast<int>(k.keypoints.size()));
  for (size_t i = 0; i < k.keypoints.size(); ++i) {
    const cv::KeyPoint& kp = k.keypoints[i];
    v1::KeyframeFeature* f = out->add_features();
    f->set_x_px(kp.pt.x);
    f->set_y_px(kp.pt.y);
    f->set_octave(kp.octave);
    f->set_size_px(kp.size);
    f->set_angle_deg(kp.angle);
    f->set_feature_descriptor(
        std::string(reinterpret_cast<const char*>(k.descriptors.ptr<uint8_t>(static_cast<int>(i))),
                    32));
    f->set_map_point_id(k.map_point_ids[i]);
  }
}

// The stored intrinsics of a keyframe (all zeros = unknown).
bool IntrinsicsFromProto(const v1::Keyframe& k, CameraIntrinsics* out) {
  if (!k.has_camera() || k.camera().width_px() == 0) return false;
  const v1::KeyframeCamera& c = k.camera();
  *out = CameraIntrinsics{};
  out->width_px = static_cast<int>(c.width_px());
  out->height_px = static_cast<int>(c.height_px());
  out->fx = c.fx_px();
  out->fy = c.fy_px();
  out->cx = c.cx_px();
  out->cy = c.cy_px();
  if (c.distortion_size() == 5) {
    out->k1 = c.distortion(0);
    out->k2 = c.distortion(1);
    out->p1 = c.distortion(2);
    out->p2 = c.distortion(3);
    out->k3 = c.distortion(4);
  }
  return true;
}

bool SameIntrinsics(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.k1 == b.k1 && a.k2 == b.k2 && a.p1 == b.p1 &&
         a.p2 == b.p2 && a.k3 == b.k3;
}

// Adds keyframe `k`'s camera to `cameras` (a new entry per distinct camera).
void CollectCamera(const v1::Keyframe& k, std::vector<StoredCamera>* cameras) {
  StoredCamera c;
  c.camera_id = k.camera_id();
  c.intrinsics_known = IntrinsicsFromProto(k, &c.intrinsics);
  for (StoredCamera& e : *cameras) {
    if (e.camera_id == c.camera_id && e.intrinsics_known == c.intrinsics_known &&
        (!c.intrinsics_known || SameIntrinsics(e.intrinsics, c.intrinsics))) {
      ++e.keyframes;
      return;
    }
  }
  c.first_keyframe_id = k.keyframe_id();
  c.keyframes = 1;
  cameras->push_back(std::move(c));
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
    if (s.ok()) {
      return MapCounts{response.map().keyframe_count(), response.map().map_point_count(),
                       response.map().visual_keyframe_count()};
    }
    if (s.error_code() != grpc::StatusCode::ALREADY_EXISTS) {
      return FromGrpc(s, absl::StrCat("CreateMap(", map_id, ")"));
    }
  }
  return GetCounts(map_id);
}

absl::StatusOr<MapClient::MapCounts> MapClient::GetCounts(const std::string& map_id) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::GetMapRequest request;
  request.set_name(absl::StrCat("maps/", map_id));
  v1::GetMapResponse response;
  const grpc::Status s = stub_->GetMap(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, absl::StrCat("GetMap(maps/", map_id, ")"));
  return MapCounts{response.map().keyframe_count(), response.map().map_point_count(),
                   response.map().visual_keyframe_count()};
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
  for (size_t begin = 0; begin < kfs.size();) {
    v1::BatchCreateKeyframesRequest request;
    request.set_parent(absl::StrCat("maps/", map_id));
    std::vector<int64_t> ids;
    size_t bytes = 0, end = begin;
    for (; end < kfs.size() && end - begin < batch_size; ++end) {
      v1::Keyframe kf;
      VisualKeyframeToProto(kfs[end], visual_map.camera_id, visual_map.intrinsics, &kf);
      const size_t size = kf.ByteSizeLong();
      if (end > begin && bytes + size > kMaxKeyframeBatchBytes) break;
      bytes += size;
      *request.add_keyframes() = std::move(kf);
      ids.push_back(kfs[end].id);
    }
    request.set_request_id(
        absl::StrCat(request_id_prefix, "-vkf-", kfs[begin].id, "-", kfs[end - 1].id));
    begin = end;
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

absl::StatusOr<MapClient::LoadedVisualMap> MapClient::LoadVisualMap(const std::string& map_id) {
  LoadedVisualMap out;
  const std::string parent = absl::StrCat("maps/", map_id);
  // Points first: the keyframes' features link to them.
  std::string token;
  do {
    v1::ListMapPointsRequest request;
    request.set_parent(parent);
    request.set_page_size(1000);
    request.set_page_token(token);
    v1::ListMapPointsResponse response;
    grpc::ClientContext context;
    SetDeadline(&context);
    const grpc::Status s = stub_->ListMapPoints(&context, request, &response);
    if (!s.ok()) return FromGrpc(s, absl::StrCat("ListMapPoints(", parent, ")"));
    for (const v1::MapPoint& p : response.map_points()) {
      ++out.listed_points;
      if (p.feature_descriptor().size() != 32) continue;  // cannot be matched
      vslam::StoredMapPoint q;
      q.id = p.map_point_id();
      q.p_w = {p.position().x_m(), p.position().y_m(), p.position().z_m()};
      q.descriptor = cv::Mat(1, 32, CV_8UC1);
      std::memcpy(q.descriptor.data, p.feature_descriptor().data(), 32);
      out.data.points.push_back(std::move(q));
    }
    token = response.next_page_token();
  } while (!token.empty());
  std::unordered_set<int64_t> point_ids;
  for (const vslam::StoredMapPoint& p : out.data.points) point_ids.insert(p.id);

  do {
    v1::ListKeyframesRequest request;
    request.set_parent(parent);
    request.set_page_size(100);  // the most; map-service also cuts pages by size
    request.set_page_token(token);
    v1::ListKeyframesResponse response;
    grpc::ClientContext context;
    SetDeadline(&context);
    const grpc::Status s = stub_->ListKeyframes(&context, request, &response);
    if (!s.ok()) return FromGrpc(s, absl::StrCat("ListKeyframes(", parent, ")"));
    for (const v1::Keyframe& k : response.keyframes()) {
      ++out.listed_keyframes;
      if (k.features().empty()) continue;  // a laser keyframe (or one without features)
      CollectCamera(k, &out.cameras);
      const std::string where = absl::StrCat(parent, "/keyframes/", k.keyframe_id());
      absl::StatusOr<Eigen::Isometry3d> T_map_camera = Pose3FromProto(k.pose(), "pose");
      if (!T_map_camera.ok()) {
        return absl::FailedPreconditionError(
            absl::StrCat("map-service returned ", where, ": ", T_map_camera.status().message()));
      }
      vslam::StoredKeyFrame kf;
      kf.id = k.keyframe_id();
      kf.stamp_s = static_cast<double>(k.stamp().seconds()) + 1e-9 * k.stamp().nanos();
      kf.T_cw = T_map_camera->inverse();
      const int n = k.features_size();
      kf.keypoints.reserve(n);
      kf.descriptors = cv::Mat(n, 32, CV_8UC1);
      kf.map_points.reserve(n);
      for (int i = 0; i < n; ++i) {
        const v1::KeyframeFeature& f = k.features(i);
        if (f.feature_descriptor().size() != 32) {
          return absl::FailedPreconditionError(absl::StrCat(
              "map-service returned ", where, " with features[", i, "].feature_descriptor of ",
              f.feature_descriptor().size(), " bytes"));
        }
        kf.keypoints.emplace_back(f.x_px(), f.y_px(), f.size_px(), f.angle_deg(), 0.0f,
                                  f.octave());
        std::memcpy(kf.descriptors.ptr<uint8_t>(i), f.feature_descriptor().data(), 32);
        const bool linked = f.map_point_id() > 0 && point_ids.count(f.map_point_id()) > 0;
        if (f.map_point_id() > 0 && !linked) ++out.dropped_links;
        kf.map_points.push_back(linked ? f.map_point_id() : -1);
      }
      out.data.keyframes.push_back(std::move(kf));
    }
    token = response.next_page_token();
  } while (!token.empty());
  return out;
}

}  // namespace signmap::slam_service
