// The semantic map's data model (DESIGN.md "Semantic map"; issue 4).
//
// A map is one building or floor, named by a client-chosen id ("hotel-5f";
// resource name "maps/hotel-5f"). It holds layers:
//   * text observations — single OCR reads placed on a wall (paper 001 §IV-C);
//   * text landmarks — the merged signs those reads come from;
//   * keyframes — camera poses with bag-of-words vectors and scene labels
//     (papers 000 §3.2, 002 §2.3);
//   * map points — 3D points of the visual map;
//   * occupancy grids — versioned, each Put adds a version;
//   * the topological graph — doors, intersections and corridor ends joined
//     by edges with lengths (paper 000 §3.3).
//
// Everything is in the map frame (REP-103: x forward, y left, z up, metres,
// radians counter-clockwise). Plain value types: copyable, no invariants
// beyond those documented per field; validation.h checks request data.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "libs/common/sensor_types.h"

namespace signmap::semantic_map {

// A rigid transform of a frame in the map frame, e.g. T_map_camera.
struct Pose3D {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // [m]
  // Unit quaternion (w, x, y, z); identity = axes aligned with the map.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// One map and its summary. Counts and the grid version are maintained by the
// store in the same transaction as the writes they count.
struct MapInfo {
  std::string map_id;        // [a-z][a-z0-9-]{0,62}, unique; "maps/{map_id}"
  std::string display_name;  // free text for people; may be empty
  absl::Time create_time = absl::UnixEpoch();
  absl::Time update_time = absl::UnixEpoch();  // last write of any layer
  int64_t text_observation_count = 0;
  int64_t text_landmark_count = 0;
  int64_t keyframe_count = 0;
  int64_t map_point_count = 0;
  int64_t occupancy_grid_version = 0;  // 0 = no grid yet
  // +1 with every write of text observations or landmarks (not other
  // layers): lets several map-service replicas keep landmark caches
  // consistent (optimistic concurrency, see SemanticMap).
  int64_t landmark_revision = 0;
  // Keyframes with features (the visual map; schema version 5): a
  // slam-service refuses a second visual MAPPING session on a map where
  // this is > 0.
  int64_t visual_keyframe_count = 0;
};

// One OCR read of a sign, placed on the map.
struct TextObservation {
  int64_t id = 0;           // assigned by the store (> 0), unique across maps
  std::string text;         // UTF-8 as recognised, non-empty
  double confidence = 1.0;  // recogniser confidence in [0, 1]
  Pose3D camera_pose;       // T_map_camera when the frame was taken
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // text centre on the wall [m]
  // Wall normal at the text, map frame, pointing towards the viewer; unit
  // length, or zero when unknown. Validation normalises non-zero normals.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int64_t source_keyframe_id = 0;               // keyframe of the frame; 0 = none (not checked)
  absl::Time observe_time = absl::UnixEpoch();  // capture time of the frame
};

// What a sign's text denotes.
enum class LandmarkKind {
  kUnspecified = 0,
  kRoomNumber = 1,  // digits only, optionally after "Room"/"Rm"/"No" ("512", "Room 512")
  kName = 2,        // letters with at least one capitalised word ("Dr. John Smith")
  kOther = 3,       // anything else ("exit", "2nd floor →")
};

// Classifies a landmark's text by the rules above. Pure.
LandmarkKind ClassifyLandmarkText(absl::string_view text);

// "room_number", "name", "other" or "unspecified".
absl::string_view LandmarkKindName(LandmarkKind kind);

// A merged sign: the result of merging text observations (paper 001 §IV-C).
struct TextLandmark {
  // The smallest member observation id. Stable under incremental merging:
  // when two landmarks merge, the older id survives and the other is deleted.
  int64_t id = 0;
  std::string text;  // merged (best) text
  LandmarkKind kind = LandmarkKind::kUnspecified;
  // Confidence-weighted mean of the member positions [m].
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  // Confidence-weighted mean of the members' normals, unit; zero if unknown.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double confidence_sum = 0.0;  // Σ member confidences
  int64_t observation_count = 0;
  absl::Time first_seen_time = absl::UnixEpoch();  // earliest member observe_time
  absl::Time last_seen_time = absl::UnixEpoch();   // latest member observe_time
  std::vector<int64_t> observation_ids;            // ascending

  double MeanConfidence() const {
    return observation_count > 0 ? confidence_sum / observation_count : 0.0;
  }
};

// Bytes of a keyframe feature's binary descriptor (rBRIEF, as for points).
inline constexpr size_t kKeyframeDescriptorBytes = 32;
// Most features one keyframe may carry.
inline constexpr size_t kMaxKeyframeFeatures = 10000;

// One keypoint of a visual keyframe (an ORB feature as extracted): what a
// localization session needs to match images against the stored map.
struct KeyframeFeature {
  float x_px = 0.0f;  // raw (distorted) image, x right [px], OpenCV convention
  float y_px = 0.0f;  // raw image, y down [px]
  int32_t octave = 0;       // pyramid level, 0 = full resolution, in [0, 31]
  float size_px = 0.0f;     // neighbourhood diameter at full resolution [px], >= 0
  float angle_deg = -1.0f;  // orientation [deg] in [0, 360), clockwise; -1 = none
  std::string descriptor;   // kKeyframeDescriptorBytes bytes (OpenCV byte order)
  int64_t map_point_id = 0;  // observed MapPoint::id; 0 = none (not checked)

  bool operator==(const KeyframeFeature& o) const {
    return x_px == o.x_px && y_px == o.y_px && octave == o.octave && size_px == o.size_px &&
           angle_deg == o.angle_deg && descriptor == o.descriptor &&
           map_point_id == o.map_point_id;
  }
};

// The stores' compact form of a keyframe's features (one BLOB / BYTEA):
// kKeyframeFeatureBytes per feature, in order, no header; each record is,
// little-endian,
//   offset  0  float32  x_px
//   offset  4  float32  y_px
//   offset  8  float32  size_px
//   offset 12  float32  angle_deg
//   offset 16  int64    map_point_id
//   offset 24  int32    octave
//   offset 28  32 bytes descriptor
// Empty = no features. Pack expects validated features (32-byte descriptors;
// a shorter one is zero-padded, a longer one cut).
inline constexpr size_t kKeyframeFeatureBytes = 60;
std::string PackKeyframeFeatures(const std::vector<KeyframeFeature>& features);
// INVALID_ARGUMENT when the size is not a multiple of kKeyframeFeatureBytes.
absl::StatusOr<std::vector<KeyframeFeature>> UnpackKeyframeFeatures(absl::string_view packed);

// The intrinsics of the camera that took a visual keyframe (the API's
// KeyframeCamera): what its keypoint pixels mean. width_px == 0 = unknown
// (a keyframe stored before schema version 5, or by a client that did not
// say).
struct KeyframeCamera {
  uint32_t width_px = 0;   // image width [px]; 0 = unknown (then all else is 0)
  uint32_t height_px = 0;  // image height [px]
  double fx_px = 0.0, fy_px = 0.0;  // focal lengths [px]
  double cx_px = 0.0, cy_px = 0.0;  // principal point [px]
  // plumb_bob k1, k2, p1, p2, k3, or empty = no distortion.
  std::vector<double> distortion;

  bool known() const { return width_px != 0; }
  bool operator==(const KeyframeCamera& o) const {
    return width_px == o.width_px && height_px == o.height_px && fx_px == o.fx_px &&
           fy_px == o.fy_px && cx_px == o.cx_px && cy_px == o.cy_px &&
           distortion == o.distortion;
  }
};

// The stores' form of a KeyframeCamera (one BLOB / BYTEA), little-endian:
// uint32 width_px, uint32 height_px, float64 fx_px, fy_px, cx_px, cy_px,
// then 0 or 5 float64 distortion coefficients (40 or 80 bytes). Empty =
// unknown.
std::string PackKeyframeCamera(const KeyframeCamera& camera);
// INVALID_ARGUMENT when the size is neither 0, 40 nor 80 bytes.
absl::StatusOr<KeyframeCamera> UnpackKeyframeCamera(absl::string_view packed);

// A keyframe of the visual map.
struct Keyframe {
  int64_t id = 0;                        // chosen by the SLAM session, > 0, unique per map
  absl::Time stamp = absl::UnixEpoch();  // capture time
  Pose3D pose;                           // T_map_camera
  // Sparse bag-of-words vector: (word id, TF-IDF weight ≥ 0), ascending ids.
  std::vector<std::pair<uint32_t, double>> bow_vector;
  std::string scene_label;      // ResNet scene class (paper 002); empty = none
  double scene_activity = 0.0;  // activity value of the label in [0, 1]
  // Image features of a visual keyframe, in keypoint order; empty for a
  // laser keyframe (whose pose is T_map_base) or one stored without them.
  std::vector<KeyframeFeature> features;
  std::string camera_id;  // camera that took it; empty = unknown
  KeyframeCamera camera;  // its intrinsics; unknown when !camera.known()
};

// Bytes of a map point's binary descriptor: the 256-bit rBRIEF descriptor
// of ORB / G-ORB / I-ORB (libs/vision/orb_extractor.h).
inline constexpr size_t kMapPointDescriptorBytes = 32;

// A 3D point of the visual map.
struct MapPoint {
  int64_t id = 0;  // chosen by the SLAM session, > 0, unique per map
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // map frame [m]
  std::vector<int64_t> keyframe_ids;  // keyframes observing it
  // Representative binary descriptor, kMapPointDescriptorBytes bytes, or
  // empty = none (the API's MapPoint.feature_descriptor).
  std::string descriptor;
};

// An occupancy grid in ROS nav_msgs/OccupancyGrid layout: row-major from the
// origin cell, x along columns; cells -1 = unknown, 0..100 = occupancy [%].
struct OccupancyGrid {
  int64_t version = 0;                         // assigned by the store: 1, 2, … per map
  int32_t width = 0;                           // cells along x
  int32_t height = 0;                          // cells along y
  double resolution_m = 0.05;                  // cell edge [m], > 0
  Pose2D origin;                               // pose of cell (0, 0)'s corner in the map
  std::vector<int8_t> cells;                   // width × height
  absl::Time update_time = absl::UnixEpoch();  // when this version was stored
};

// Kind of a topological node.
enum class TopoNodeKind { kUnspecified = 0, kDoor = 1, kIntersection = 2, kCorridorEnd = 3 };

// Coarse place class of the laser moving strategy (paper 000 §3.1).
enum class PlaceType {
  kUnspecified = 0,
  kCorridor = 1,
  kDoorArea = 2,
  kCorridorEnd = 3,
  kJunction = 4,
  kOpenArea = 5,
};

struct TopoNode {
  int64_t id = 0;  // 1.. within one graph
  TopoNodeKind kind = TopoNodeKind::kUnspecified;
  PlaceType place_type = PlaceType::kUnspecified;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // on the robot's path [m]
  std::vector<int64_t> keyframe_ids;  // up to three keyframes chosen here (paper 000)
  int64_t landmark_id = 0;            // the door's text landmark; 0 for other kinds
  std::string label;                  // the door's text; empty for other kinds
};

// A passable route between two nodes (undirected; from < to).
struct TopoEdge {
  int64_t from_node_id = 0;
  int64_t to_node_id = 0;
  double length_m = 0.0;  // along the path [m]
};

struct TopologicalGraph {
  std::vector<TopoNode> nodes;                // ascending ids
  std::vector<TopoEdge> edges;                // ascending (from, to)
  absl::Time build_time = absl::UnixEpoch();  // when it was built or stored
};

// Pagination (AIP-158). page_size 0 = the service default; tokens are opaque
// (page_token.h) and only valid for the same list call.
struct PageRequest {
  int page_size = 0;
  std::string page_token;  // empty = first page
};

template <typename T>
struct Page {
  std::vector<T> items;
  std::string next_page_token;  // empty = this is the last page
};

// Result of an idempotent batch write.
struct BatchWriteResult {
  std::vector<int64_t> ids;  // ids of the written items, in request order
  bool replayed = false;     // true: the request id had been seen; nothing written
};

}  // namespace signmap::semantic_map
