#include "services/map/conversions.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace signmap::map_service {
namespace {

// The domain enums mirror the proto enums value for value.
using semantic_map::LandmarkKind;
using semantic_map::PlaceType;
using semantic_map::TopoNodeKind;
static_assert(static_cast<int>(LandmarkKind::kRoomNumber) == v1::LANDMARK_KIND_ROOM_NUMBER);
static_assert(static_cast<int>(LandmarkKind::kName) == v1::LANDMARK_KIND_NAME);
static_assert(static_cast<int>(LandmarkKind::kOther) == v1::LANDMARK_KIND_OTHER);
static_assert(static_cast<int>(TopoNodeKind::kDoor) == v1::TOPOLOGICAL_NODE_KIND_DOOR);
static_assert(static_cast<int>(TopoNodeKind::kIntersection) ==
              v1::TOPOLOGICAL_NODE_KIND_INTERSECTION);
static_assert(static_cast<int>(TopoNodeKind::kCorridorEnd) ==
              v1::TOPOLOGICAL_NODE_KIND_CORRIDOR_END);
static_assert(static_cast<int>(PlaceType::kOpenArea) == v1::PLACE_TYPE_OPEN_AREA);
static_assert(static_cast<int>(PlaceType::kJunction) == v1::PLACE_TYPE_JUNCTION);

Eigen::Vector3d FromProto(const v1::Point3& p) { return {p.x_m(), p.y_m(), p.z_m()}; }
Eigen::Vector3d FromProto(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

void ToProto(const Eigen::Vector3d& p, v1::Point3* out) {
  out->set_x_m(p.x());
  out->set_y_m(p.y());
  out->set_z_m(p.z());
}

void ToProto(const Eigen::Vector3d& v, v1::Vector3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

semantic_map::Pose3D FromProto(const v1::Pose3& p) {
  semantic_map::Pose3D pose;
  pose.position_m = FromProto(p.position());
  if (p.has_orientation()) {
    const v1::Quaternion& q = p.orientation();
    pose.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  }
  return pose;
}

void ToProto(const semantic_map::Pose3D& pose, v1::Pose3* out) {
  ToProto(pose.position_m, out->mutable_position());
  v1::Quaternion* q = out->mutable_orientation();
  q->set_w(pose.orientation.w());
  q->set_x(pose.orientation.x());
  q->set_y(pose.orientation.y());
  q->set_z(pose.orientation.z());
}

}  // namespace

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  // absl and gRPC share the canonical code numbering.
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

absl::StatusOr<std::string> ParseMapName(absl::string_view name, absl::string_view field) {
  constexpr absl::string_view kPrefix = "maps/";
  if (!absl::StartsWith(name, kPrefix) || name.size() == kPrefix.size() ||
      absl::StrContains(name.substr(kPrefix.size()), '/')) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": must be \"maps/{map}\", got \"", name, "\""));
  }
  return std::string(name.substr(kPrefix.size()));
}

std::string MapName(absl::string_view map_id) { return absl::StrCat("maps/", map_id); }

absl::Time FromProto(const google::protobuf::Timestamp& t) {
  return absl::FromUnixSeconds(t.seconds()) + absl::Nanoseconds(t.nanos());
}

void ToProto(absl::Time t, google::protobuf::Timestamp* out) {
  const int64_t seconds = absl::ToUnixSeconds(t);  // floor
  out->set_seconds(seconds);
  out->set_nanos(
      static_cast<int32_t>(absl::ToInt64Nanoseconds(t - absl::FromUnixSeconds(seconds))));
}

void ToProto(const semantic_map::MapInfo& map, v1::Map* out) {
  out->set_name(MapName(map.map_id));
  out->set_display_name(map.display_name);
  ToProto(map.create_time, out->mutable_create_time());
  ToProto(map.update_time, out->mutable_update_time());
  out->set_text_observation_count(map.text_observation_count);
  out->set_text_landmark_count(map.text_landmark_count);
  out->set_keyframe_count(map.keyframe_count);
  out->set_occupancy_grid_version(map.occupancy_grid_version);
  out->set_map_point_count(map.map_point_count);
  out->set_visual_keyframe_count(map.visual_keyframe_count);
}

absl::StatusOr<semantic_map::TextObservation> FromProto(const v1::TextObservation& in,
                                                        absl::string_view field) {
  if (!in.has_position()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".position: required"));
  }
  semantic_map::TextObservation o;
  o.text = in.text();
  o.confidence = in.confidence();
  o.camera_pose = FromProto(in.camera_pose());
  o.position_m = FromProto(in.position());
  o.normal = FromProto(in.normal());
  o.source_keyframe_id = in.source_keyframe_id();
  o.observe_time = FromProto(in.observe_time());
  return o;
}

void ToProto(const semantic_map::TextObservation& in, absl::string_view map_id,
             v1::TextObservation* out) {
  out->set_name(absl::StrCat("maps/", map_id, "/textObservations/", in.id));
  out->set_text(in.text);
  out->set_confidence(in.confidence);
  ToProto(in.camera_pose, out->mutable_camera_pose());
  ToProto(in.position_m, out->mutable_position());
  ToProto(in.normal, out->mutable_normal());
  out->set_source_keyframe_id(in.source_keyframe_id);
  ToProto(in.observe_time, out->mutable_observe_time());
}

void ToProto(const semantic_map::TextLandmark& in, absl::string_view map_id,
             v1::TextLandmark* out) {
  out->set_name(absl::StrCat("maps/", map_id, "/textLandmarks/", in.id));
  out->set_text(in.text);
  out->set_kind(static_cast<v1::LandmarkKind>(in.kind));
  ToProto(in.position_m, out->mutable_position());
  ToProto(in.normal, out->mutable_normal());
  out->set_mean_confidence(in.MeanConfidence());
  out->set_observation_count(in.observation_count);
  ToProto(in.first_seen_time, out->mutable_first_seen_time());
  ToProto(in.last_seen_time, out->mutable_last_seen_time());
  for (const int64_t id : in.observation_ids) out->add_observation_ids(id);
}

absl::StatusOr<semantic_map::MapPoint> FromProto(const v1::MapPoint& in, absl::string_view field) {
  if (!in.has_position()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".position: required"));
  }
  semantic_map::MapPoint p;
  p.id = in.map_point_id();
  p.position_m = FromProto(in.position());
  p.keyframe_ids.assign(in.keyframe_ids().begin(), in.keyframe_ids().end());
  p.descriptor = in.feature_descriptor();
  return p;
}

void ToProto(const semantic_map::MapPoint& in, absl::string_view map_id, v1::MapPoint* out) {
  out->set_name(absl::StrCat("maps/", map_id, "/mapPoints/", in.id));
  out->set_map_point_id(in.id);
  ToProto(in.position_m, out->mutable_position());
  for (const int64_t k : in.keyframe_ids) out->add_keyframe_ids(k);
  out->set_feature_descriptor(in.descriptor);
}

semantic_map::Keyframe FromProto(const v1::Keyframe& in) {
  semantic_map::Keyframe k;
  k.id = in.keyframe_id();
  k.stamp = FromProto(in.stamp());
  k.pose = FromProto(in.pose());
  for (const v1::BowEntry& e : in.bow_vector()) k.bow_vector.push_back({e.word_id(), e.weight()});
  k.scene_label = in.scene_label();
  k.scene_activity = in.scene_activity();
  k.camera_id = in.camera_id();
  if (in.has_camera()) {
    const v1::KeyframeCamera& c = in.camera();
    k.camera.width_px = c.width_px();
    k.camera.height_px = c.height_px();
    k.camera.fx_px = c.fx_px();
    k.camera.fy_px = c.fy_px();
    k.camera.cx_px = c.cx_px();
    k.camera.cy_px = c.cy_px();
    k.camera.distortion.assign(c.distortion().begin(), c.distortion().end());
  }
  k.features.reserve(in.features_size());
  for (const v1::KeyframeFeature& f : in.features()) {
    semantic_map::KeyframeFeature g;
    g.x_px = f.x_px();
    g.y_px = f.y_px();
    g.octave = f.octave();
    g.size_px = f.size_px();
    g.angle_deg = f.angle_deg();
    g.descriptor = f.feature_descriptor();
    g.map_point_id = f.map_point_id();
    k.features.push_back(std::move(g));
  }
  return k;
}

void ToProto(const semantic_map::Keyframe& in, absl::string_view map_id, v1::Keyframe* out) {
  out->set_name(absl::StrCat("maps/", map_id, "/keyframes/", in.id));
  out->set_keyframe_id(in.id);
  ToProto(in.stamp, out->mutable_stamp());
  ToProto(in.pose, out->mutable_pose());
  for (const auto& [word, weight] : in.bow_vector) {
    v1::BowEntry* e = out->add_bow_vector();
    e->set_word_id(word);
    e->set_weight(weight);
  }
  out->set_scene_label(in.scene_label);
  out->set_scene_activity(in.scene_activity);
  out->set_camera_id(in.camera_id);
  if (in.camera.known()) {
    v1::KeyframeCamera* c = out->mutable_camera();
    c->set_width_px(in.camera.width_px);
    c->set_height_px(in.camera.height_px);
    c->set_fx_px(in.camera.fx_px);
    c->set_fy_px(in.camera.fy_px);
    c->set_cx_px(in.camera.cx_px);
    c->set_cy_px(in.camera.cy_px);
    for (double d : in.camera.distortion) c->add_distortion(d);
  }
  out->mutable_features()->Reserve(static_cast<int>(in.features.size()));
  for (const semantic_map::KeyframeFeature& f : in.features) {
    v1::KeyframeFeature* g = out->add_features();
    g->set_x_px(f.x_px);
    g->set_y_px(f.y_px);
    g->set_octave(f.octave);
    g->set_size_px(f.size_px);
    g->set_angle_deg(f.angle_deg);
    g->set_feature_descriptor(f.descriptor);
    g->set_map_point_id(f.map_point_id);
  }
}

semantic_map::OccupancyGrid FromProto(const v1::OccupancyGrid& in) {
  semantic_map::OccupancyGrid g;
  g.width = in.width();
  g.height = in.height();
  g.resolution_m = in.resolution_m();
  g.origin = {in.origin().x_m(), in.origin().y_m(), in.origin().yaw_rad()};
  g.cells.assign(in.cells().begin(), in.cells().end());  // char → int8 per byte
  return g;
}

void ToProto(const semantic_map::OccupancyGrid& in, v1::OccupancyGrid* out) {
  out->set_version(in.version);
  out->set_width(in.width);
  out->set_height(in.height);
  out->set_resolution_m(in.resolution_m);
  out->mutable_origin()->set_x_m(in.origin.x_m);
  out->mutable_origin()->set_y_m(in.origin.y_m);
  out->mutable_origin()->set_yaw_rad(in.origin.yaw_rad);
  out->set_cells(std::string(in.cells.begin(), in.cells.end()));
  ToProto(in.update_time, out->mutable_update_time());
}

void ToProto(const semantic_map::TopologicalGraph& in, absl::string_view map_id,
             v1::TopologicalGraph* out) {
  for (const semantic_map::TopoNode& n : in.nodes) {
    v1::TopologicalNode* node = out->add_nodes();
    node->set_node_id(n.id);
    node->set_kind(static_cast<v1::TopologicalNodeKind>(n.kind));
    node->set_place_type(static_cast<v1::PlaceType>(n.place_type));
    node->mutable_position()->set_x_m(n.position_m.x());
    node->mutable_position()->set_y_m(n.position_m.y());
    for (const int64_t k : n.keyframe_ids) node->add_keyframe_ids(k);
    if (n.landmark_id != 0) {
      node->set_landmark(absl::StrCat("maps/", map_id, "/textLandmarks/", n.landmark_id));
    }
    node->set_label(n.label);
  }
  for (const semantic_map::TopoEdge& e : in.edges) {
    v1::TopologicalEdge* edge = out->add_edges();
    edge->set_from_node_id(e.from_node_id);
    edge->set_to_node_id(e.to_node_id);
    edge->set_length_m(e.length_m);
  }
  if (in.build_time != absl::UnixEpoch()) ToProto(in.build_time, out->mutable_build_time());
}

}  // namespace signmap::map_service
