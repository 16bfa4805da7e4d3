// Internal helpers shared by the SQLite and PostgreSQL MapStores: time and
// page conventions, the column lists, and the mapping of table rows to and
// from domain types, which both schemas lay out alike (the same column names
// and order; only list and blob columns are stored differently). Not a
// public API: include only from sqlite_map_store*.cc, postgres_map_store*.cc
// and their internal headers. Each store still writes its own statements,
// with these column lists spliced in.
//
// Row readers are templates over a row view `Row` with
//   int64_t Int(int column) const; double Double(int column) const;
//   std::string Text(int column) const; std::string Blob(int column) const;
// (sqlite::Stmt as it is; pg_internal::PgRow for a pg::Result row). They
// skip id-list columns (a BLOB in SQLite, BIGINT[] in PostgreSQL), which
// each store reads itself.
//
// Row binders (Bind*) append one row's values, in the order of the
// matching k*InsertColumns list, to a sink `Values` with
//   Values& Text(absl::string_view); Values& Int(int64_t); Values& Double(double);
//   Values& Bytes(absl::string_view);                 // BLOB / BYTEA
//   Values& IntArray(const std::vector<int64_t>&);    // packed BLOB / BIGINT[]
// (sqlite_internal::StmtValues binding parameters 1, 2, …; pg::Params).
//
// Thread safety: pure functions.
#pragma once

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "libs/semantic_map/map_store.h"
#include "libs/semantic_map/map_types.h"
#include "libs/semantic_map/page_token.h"

namespace signmap::semantic_map::store_internal {

// Times are stored as Unix microseconds.
inline int64_t Micros(absl::Time t) { return absl::ToUnixMicros(t); }
inline absl::Time FromMicros(int64_t us) { return absl::FromUnixMicros(us); }

inline absl::Status NotFound(absl::string_view map_id) {
  return absl::NotFoundError(absl::StrCat("map '", map_id, "' not found"));
}

// ReplaceTextLandmarks' optimistic-concurrency check (expected < 0: none).
inline absl::Status CheckExpectedRevision(absl::string_view map_id, int64_t expected,
                                          int64_t actual) {
  if (expected < 0 || expected == actual) return absl::OkStatus();
  return absl::AbortedError(absl::StrCat("map '", map_id, "': landmarks changed (revision ", actual,
                                         ", expected ", expected, "); reload and retry"));
}

// Rows per page + 1 probe row telling whether another page follows.
inline int64_t Limit(const PageRequest& page) { return std::max(1, page.page_size) + 1; }

// The id after which an id-ordered page starts: 0 for the first page, else
// the token's key. INVALID_ARGUMENT for a malformed token or one of another
// scope (e.g. a keyframe token used to list map points).
inline absl::StatusOr<int64_t> PageStart(absl::string_view scope, const PageRequest& page) {
  if (page.page_token.empty()) return int64_t{0};
  return DecodeIntPageToken(scope, page.page_token);
}

// Trims the probe row and sets the next token from the last item's key.
template <typename T, typename KeyFn>
Page<T> FinishPage(std::vector<T> items, const PageRequest& page, absl::string_view scope,
                   KeyFn key) {
  Page<T> out;
  const size_t size = static_cast<size_t>(std::max(1, page.page_size));
  if (items.size() > size) {
    items.resize(size);
    out.next_page_token = EncodePageToken(scope, key(items.back()));
  }
  out.items = std::move(items);
  return out;
}

// The answer to a batch whose request id the store already recorded, as
// (stored_kind, stored_fingerprint, stored_ids): the first write's ids,
// replayed; FAILED_PRECONDITION when the id was used for another kind of
// write ("keyframes", "map_points", ...) or another payload.
inline absl::StatusOr<BatchWriteResult> Replay(absl::string_view kind, const BatchKey& key,
                                               absl::string_view stored_kind,
                                               uint64_t stored_fingerprint,
                                               std::vector<int64_t> stored_ids) {
  if (stored_kind != kind || stored_fingerprint != key.fingerprint) {
    return absl::FailedPreconditionError(
        absl::StrCat("request_id '", key.request_id, "' was already used for a different request"));
  }
  BatchWriteResult result;
  result.ids = std::move(stored_ids);
  result.replayed = true;
  return result;
}

// The number of columns in a comma-separated column list.
constexpr int ColumnCount(const char* columns) {
  int n = 1;
  for (const char* c = columns; *c != '\0'; ++c) n += *c == ',' ? 1 : 0;
  return n;
}

// Columns of `maps`, in ReadMap's order.
inline constexpr char kMapColumns[] =
    "map_id, display_name, create_us, update_us, observation_count, landmark_count, "
    "keyframe_count, map_point_count, grid_version, landmark_revision, visual_keyframe_count";
// Columns of `text_observations`, in ReadObservation's order.
inline constexpr char kObservationColumns[] =
    "id, text, confidence, cam_x, cam_y, cam_z, cam_qw, cam_qx, cam_qy, cam_qz, x, y, z, nx, ny, "
    "nz, keyframe_id, observe_us";
// Columns an observation insert sets, in BindObservation's order (the id
// is drawn by the database).
inline constexpr char kObservationInsertColumns[] =
    "map_id, text, confidence, cam_x, cam_y, cam_z, cam_qw, cam_qx, cam_qy, cam_qz, x, y, z, nx, "
    "ny, nz, keyframe_id, observe_us";
// Scalar columns of `text_landmarks`, in ReadLandmark's order; the stores
// append observation_ids (a blob in SQLite, BIGINT[] in PostgreSQL).
inline constexpr char kLandmarkColumns[] =
    "id, text, kind, x, y, z, nx, ny, nz, confidence_sum, observation_count, first_us, last_us";
inline constexpr int kLandmarkColumnCount = ColumnCount(kLandmarkColumns);
// Columns a landmark insert sets, in BindLandmark's order.
inline constexpr char kLandmarkInsertColumns[] =
    "map_id, id, text, kind, x, y, z, nx, ny, nz, confidence_sum, observation_count, first_us, "
    "last_us, observation_ids";
// Scalar columns of `keyframes`, in ReadKeyframe's order; the stores append
// the bag-of-words columns and then scene_label, scene_activity (likewise
// after BindKeyframePose's map_id and these).
inline constexpr char kKeyframeColumns[] = "id, stamp_us, x, y, z, qw, qx, qy, qz";
inline constexpr int kKeyframeColumnCount = ColumnCount(kKeyframeColumns);
// Columns of `keyframes` after the bag-of-words and scene columns, in
// BindKeyframeFeatures' / ReadKeyframeFeatures' order (features and
// camera_id since schema version 4, camera since 5).
inline constexpr char kKeyframeFeatureColumns[] = "features, camera_id, camera";
// Scalar columns of `map_points`, in ReadMapPoint's order; the stores
// append keyframe_ids and descriptor.
inline constexpr char kMapPointColumns[] = "id, x, y, z";
inline constexpr int kMapPointColumnCount = ColumnCount(kMapPointColumns);
// Columns a map point insert sets, in BindMapPoint's order.
inline constexpr char kMapPointInsertColumns[] = "map_id, id, x, y, z, keyframe_ids, descriptor";
// Columns of `occupancy_grids` but map_id, in ReadGrid's order.
inline constexpr char kGridColumns[] =
    "version, width, height, resolution_m, origin_x, origin_y, origin_yaw, cells, update_us";
// Columns a grid insert sets, in BindGrid's order.
inline constexpr char kGridInsertColumns[] =
    "map_id, version, width, height, resolution_m, origin_x, origin_y, origin_yaw, cells, "
    "update_us";
// Columns of `topo_nodes` but map_id, in ReadTopoNode's order (which skips
// keyframe_ids, column 5).
inline constexpr char kTopoNodeColumns[] =
    "id, kind, place_type, x, y, keyframe_ids, landmark_id, label";
inline constexpr int kTopoNodeKeyframeIdsColumn = 5;
// Columns a topological node insert sets, in BindTopoNode's order.
inline constexpr char kTopoNodeInsertColumns[] =
    "map_id, id, kind, place_type, x, y, keyframe_ids, landmark_id, label";
// Columns a topological edge insert sets, in BindTopoEdge's order.
inline constexpr char kTopoEdgeInsertColumns[] = "map_id, from_id, to_id, length_m";

template <typename Row>
MapInfo ReadMap(const Row& r) {
  MapInfo m;
  m.map_id = r.Text(0);
  m.display_name = r.Text(1);
  m.create_time = FromMicros(r.Int(2));
  m.update_time = FromMicros(r.Int(3));
  m.text_observation_count = r.Int(4);
  m.text_landmark_count = r.Int(5);
  m.keyframe_count = r.Int(6);
  m.map_point_count = r.Int(7);
  m.occupancy_grid_version = r.Int(8);
  m.landmark_revision = r.Int(9);
  m.visual_keyframe_count = r.Int(10);
  return m;
}

template <typename Row>
TextObservation ReadObservation(const Row& r) {
  TextObservation o;
  o.id = r.Int(0);
  o.text = r.Text(1);
  o.confidence = r.Double(2);
  o.camera_pose.position_m = {r.Double(3), r.Double(4), r.Double(5)};
  o.camera_pose.orientation =
      Eigen::Quaterniond(r.Double(6), r.Double(7), r.Double(8), r.Double(9));
  o.position_m = {r.Double(10), r.Double(11), r.Double(12)};
  o.normal = {r.Double(13), r.Double(14), r.Double(15)};
  o.source_keyframe_id = r.Int(16);
  o.observe_time = FromMicros(r.Int(17));
  return o;
}

// All but observation_ids.
template <typename Row>
TextLandmark ReadLandmark(const Row& r) {
  TextLandmark l;
  l.id = r.Int(0);
  l.text = r.Text(1);
  l.kind = static_cast<LandmarkKind>(r.Int(2));
  l.position_m = {r.Double(3), r.Double(4), r.Double(5)};
  l.normal = {r.Double(6), r.Double(7), r.Double(8)};
  l.confidence_sum = r.Double(9);
  l.observation_count = r.Int(10);
  l.first_seen_time = FromMicros(r.Int(11));
  l.last_seen_time = FromMicros(r.Int(12));
  return l;
}

// Id, stamp and pose.
template <typename Row>
Keyframe ReadKeyframe(const Row& r) {
  Keyframe k;
  k.id = r.Int(0);
  k.stamp = FromMicros(r.Int(1));
  k.pose.position_m = {r.Double(2), r.Double(3), r.Double(4)};
  k.pose.orientation = Eigen::Quaterniond(r.Double(5), r.Double(6), r.Double(7), r.Double(8));
  return k;
}

// Id and position.
template <typename Row>
MapPoint ReadMapPoint(const Row& r) {
  MapPoint p;
  p.id = r.Int(0);
  p.position_m = {r.Double(1), r.Double(2), r.Double(3)};
  return p;
}

// Version, size, resolution, origin, cells and update time.
template <typename Row>
OccupancyGrid ReadGrid(const Row& r) {
  OccupancyGrid g;
  g.version = r.Int(0);
  g.width = static_cast<int32_t>(r.Int(1));
  g.height = static_cast<int32_t>(r.Int(2));
  g.resolution_m = r.Double(3);
  g.origin = {r.Double(4), r.Double(5), r.Double(6)};
  const std::string cells = r.Blob(7);
  g.cells.assign(cells.begin(), cells.end());
  g.update_time = FromMicros(r.Int(8));
  return g;
}

// All but keyframe_ids.
template <typename Row>
TopoNode ReadTopoNode(const Row& r) {
  TopoNode n;
  n.id = r.Int(0);
  n.kind = static_cast<TopoNodeKind>(r.Int(1));
  n.place_type = static_cast<PlaceType>(r.Int(2));
  n.position_m = {r.Double(3), r.Double(4)};
  n.landmark_id = r.Int(6);
  n.label = r.Text(7);
  return n;
}

// The not-found message of GetOccupancyGrid (version 0 = the latest).
inline absl::Status GridNotFound(absl::string_view map_id, int64_t version) {
  return absl::NotFoundError(
      version == 0 ? absl::StrCat("map '", map_id, "' has no grid")
                   : absl::StrCat("map '", map_id, "' has no grid version ", version));
}

template <typename Values>
void BindObservation(absl::string_view map_id, const TextObservation& o, Values& v) {
  const Eigen::Quaterniond& q = o.camera_pose.orientation;
  v.Text(map_id).Text(o.text).Double(o.confidence);
  for (int k = 0; k < 3; ++k) v.Double(o.camera_pose.position_m[k]);
  v.Double(q.w()).Double(q.x()).Double(q.y()).Double(q.z());
  for (int k = 0; k < 3; ++k) v.Double(o.position_m[k]);
  for (int k = 0; k < 3; ++k) v.Double(o.normal[k]);
  v.Int(o.source_keyframe_id).Int(Micros(o.observe_time));
}

template <typename Values>
void BindLandmark(absl::string_view map_id, const TextLandmark& l, Values& v) {
  v.Text(map_id).Int(l.id).Text(l.text).Int(static_cast<int64_t>(l.kind));
  for (int k = 0; k < 3; ++k) v.Double(l.position_m[k]);
  for (int k = 0; k < 3; ++k) v.Double(l.normal[k]);
  v.Double(l.confidence_sum).Int(l.observation_count);
  v.Int(Micros(l.first_seen_time)).Int(Micros(l.last_seen_time)).IntArray(l.observation_ids);
}

// map_id, then kKeyframeColumns; the store appends the rest.
template <typename Values>
void BindKeyframePose(absl::string_view map_id, const Keyframe& k, Values& v) {
  const Eigen::Quaterniond& q = k.pose.orientation;
  v.Text(map_id).Int(k.id).Int(Micros(k.stamp));
  for (int i = 0; i < 3; ++i) v.Double(k.pose.position_m[i]);
  v.Double(q.w()).Double(q.x()).Double(q.y()).Double(q.z());
}

// kKeyframeFeatureColumns: the packed features (map_types.h), the camera id
// and the packed camera intrinsics.
template <typename Values>
void BindKeyframeFeatures(const Keyframe& k, Values& v) {
  v.Bytes(PackKeyframeFeatures(k.features)).Text(k.camera_id).Bytes(PackKeyframeCamera(k.camera));
}

// Reads kKeyframeFeatureColumns starting at `column`; DATA_LOSS naming the
// keyframe when the stored blob is not a whole number of records.
template <typename Row>
absl::Status ReadKeyframeFeatures(const Row& r, int column, Keyframe* k) {
  absl::StatusOr<std::vector<KeyframeFeature>> features = UnpackKeyframeFeatures(r.Blob(column));
  if (!features.ok()) {
    return absl::DataLossError(
        absl::StrCat("keyframe ", k->id, ": stored ", features.status().message()));
  }
  k->features = *std::move(features);
  k->camera_id = r.Text(column + 1);
  absl::StatusOr<KeyframeCamera> camera = UnpackKeyframeCamera(r.Blob(column + 2));
  if (!camera.ok()) {
    return absl::DataLossError(
        absl::StrCat("keyframe ", k->id, ": stored ", camera.status().message()));
  }
  k->camera = *std::move(camera);
  return absl::OkStatus();
}

// Keyframes with features (MapInfo::visual_keyframe_count counts them).
inline int64_t CountVisual(const std::vector<Keyframe>& keyframes) {
  int64_t n = 0;
  for (const Keyframe& k : keyframes) n += k.features.empty() ? 0 : 1;
  return n;
}

template <typename Values>
void BindMapPoint(absl::string_view map_id, const MapPoint& p, Values& v) {
  v.Text(map_id).Int(p.id).Double(p.position_m.x()).Double(p.position_m.y());
  v.Double(p.position_m.z()).IntArray(p.keyframe_ids).Bytes(p.descriptor);
}

// `grid` stored as `version`, updated at `now`.
template <typename Values>
void BindGrid(absl::string_view map_id, const OccupancyGrid& grid, int64_t version, absl::Time now,
              Values& v) {
  v.Text(map_id).Int(version).Int(grid.width).Int(grid.height).Double(grid.resolution_m);
  v.Double(grid.origin.x_m).Double(grid.origin.y_m).Double(grid.origin.yaw_rad);
  v.Bytes(absl::string_view(reinterpret_cast<const char*>(grid.cells.data()), grid.cells.size()));
  v.Int(Micros(now));
}

template <typename Values>
void BindTopoNode(absl::string_view map_id, const TopoNode& n, Values& v) {
  v.Text(map_id).Int(n.id).Int(static_cast<int64_t>(n.kind));
  v.Int(static_cast<int64_t>(n.place_type)).Double(n.position_m.x()).Double(n.position_m.y());
  v.IntArray(n.keyframe_ids).Int(n.landmark_id).Text(n.label);
}

template <typename Values>
void BindTopoEdge(absl::string_view map_id, const TopoEdge& e, Values& v) {
  v.Text(map_id).Int(e.from_node_id).Int(e.to_node_id).Double(e.length_m);
}

}  // namespace signmap::semantic_map::store_internal
